"""FR3 progress (eq. 25, ``eq:progress_fr3``): position and orientation errors relative to their
initial values, each averaged over the final 25% of the episode, then the minimum clipped; 0 on collision."""
from __future__ import annotations

import math

import torch
from torch import Tensor

FINAL_FRACTION = 0.25


def rotation_error(quat: Tensor, goal_quat: Tensor) -> Tensor:
    """Angle [rad] between unit quaternions (w, x, y, z) [..., 4] and goal [..., 4] (either sign)."""
    dot = (quat * goal_quat).sum(-1).abs().clamp(max=1.0)
    return 2.0 * torch.acos(dot)


def pose_errors(ee_pos: Tensor, ee_quat: Tensor, goal_pos: Tensor, goal_quat: Tensor) -> tuple[Tensor, Tensor]:
    """(e_p, e_theta) [B, N]: ee_pos [B, N, 3], ee_quat [B, N, 4], goal_pos [B, 3], goal_quat [B, 4]."""
    e_p = (ee_pos - goal_pos[:, None]).norm(dim=-1)
    e_theta = rotation_error(ee_quat, goal_quat[:, None].expand_as(ee_quat))
    return e_p, e_theta


def fr3_progress(ee_pos: Tensor, ee_quat: Tensor, goal_pos: Tensor, goal_quat: Tensor, collided: Tensor) -> Tensor:
    """[B] progress of episodes recorded from reset on: ee_pos [B, N + 1, 3], ee_quat [B, N + 1, 4]."""
    if ee_pos.dim() != 3 or ee_pos.shape[1] < 2:
        raise ValueError(f"ee_pos: expected [B, N + 1, 3] with N >= 1 steps, got {list(ee_pos.shape)}")
    e_p, e_theta = pose_errors(ee_pos, ee_quat, goal_pos, goal_quat)
    if not bool((e_p[:, 0] > 0).all() and (e_theta[:, 0] > 0).all()):
        raise ValueError(f"initial pose errors: expected e_p^0 > 0 and e_theta^0 > 0 for every episode, got "
                         f"{e_p[:, 0].tolist()} m and {e_theta[:, 0].tolist()} rad")
    steps = e_p.shape[1] - 1
    window = slice(1 + steps - math.ceil(FINAL_FRACTION * steps), None)
    position = 1.0 - e_p[:, window].mean(1) / e_p[:, 0]
    orientation = 1.0 - e_theta[:, window].mean(1) / e_theta[:, 0]
    score = torch.minimum(position, orientation).clamp(0.0, 1.0)
    return torch.where(collided.to(torch.bool), torch.zeros_like(score), score)
