"""FR3 progress (eq. 25, ``eq:progress_fr3``): position and orientation errors relative to their
initial values, each averaged over the final 25% of the episode, then the minimum clipped; 0 on collision."""
from __future__ import annotations

import torch
from torch import Tensor

from torch_proxpi.tasks.metrics import clipped_min, error_reduction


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
    e_p, e_theta = pose_errors(ee_pos, ee_quat, goal_pos.to(ee_pos), goal_quat.to(ee_quat))
    return clipped_min(error_reduction(e_p[:, 1:], e_p[:, 0], "e_p"),
                       error_reduction(e_theta[:, 1:], e_theta[:, 0], "e_theta"), collided=collided)
