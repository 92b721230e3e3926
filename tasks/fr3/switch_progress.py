"""Progress of the target switch: eq. 25 against the command in force at the end of the episode.

Each error is measured relative to its value when its command was issued: the position error to the
switched target from the switch on (before it the arm was sent elsewhere, so the start-to-target
distance would credit a controller for the way to the *training* target), the orientation error from
reset on (the commanded orientation never changes). Both are averaged over the final 25% of the
episode, then the minimum is clipped to [0, 1]; 0 on collision. Without a switch (``switch_step`` 0)
this is eq. 25 exactly, as in :func:`torch_proxpi.tasks.fr3.progress.fr3_progress`.
"""
from __future__ import annotations

from torch import Tensor

from torch_proxpi.tasks.fr3.progress import pose_errors
from torch_proxpi.tasks.metrics import clipped_min, error_reduction

_TIME_TOLERANCE = 1e-5  # [s] recorded times are float32: 1e-6 s resolution at 16 s


def switch_step(times: Tensor, switch_time: float | None) -> int:
    """The first recorded step at or after ``switch_time`` (times [N + 1] s from reset); 0 without a switch."""
    if switch_time is None:
        return 0
    after = (times >= switch_time - _TIME_TOLERANCE).nonzero()
    if after.numel() == 0:
        raise ValueError(f"switch_time {switch_time} s: the episode ended at {float(times[-1]):.3f} s, "
                         f"before the switch")
    return int(after[0, 0])


def switch_progress(ee_pos: Tensor, ee_quat: Tensor, goal_pos: Tensor, goal_quat: Tensor, switch_at: int,
                    collided: Tensor) -> Tensor:
    """[B] progress: ee_pos [B, N + 1, 3], ee_quat [B, N + 1, 4] from reset on; goal_pos [B, 3], goal_quat [B, 4]
    the final command; ``switch_at`` the step at which goal_pos was commanded (0: from reset on)."""
    if ee_pos.dim() != 3 or ee_pos.shape[1] < 2:
        raise ValueError(f"ee_pos: expected [B, N + 1, 3] with N >= 1 steps, got {list(ee_pos.shape)}")
    if not 0 <= switch_at < ee_pos.shape[1]:
        raise ValueError(f"switch_at: expected a recorded step in [0, {ee_pos.shape[1] - 1}], got {switch_at}")
    e_p, e_theta = pose_errors(ee_pos, ee_quat, goal_pos.to(ee_pos), goal_quat.to(ee_quat))
    return clipped_min(error_reduction(e_p[:, 1:], e_p[:, switch_at], "e_p at the switch"),
                       error_reduction(e_theta[:, 1:], e_theta[:, 0], "e_theta"), collided=collided)
