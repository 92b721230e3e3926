"""Progress of the behaviour-mismatch platforms (eqs. 26, 27) and of their in-distribution stand.

Every function takes the base signals after each control step, ``height [B, N]`` and
``quat [B, N, 4]`` (w, x, y, z), averages each component over the final 25% of the episode, takes
their minimum and clips it to [0, 1] (tasks.metrics). There are no obstacles, so nothing collides.

In distribution (``task.ood=false``) the command is the prior's own behaviour, standing: the same
components measure how far the robot stays from the commanded stance, normalised by the range of
the out-of-distribution command (1: holds the stance, 0: off by as much as the rear-up or squat).
"""
from __future__ import annotations

import math

import torch
from torch import Tensor

from torch_proxpi.tasks.locomotion.posture import angle_between, body_axis, commanded_nose, uprightness
from torch_proxpi.tasks.metrics import clipped_min, final_window_mean
from torch_proxpi.validation import check_shape


def pitch_progress(quat: Tensor, heading_xy: Tensor, pitch: Tensor, span: float) -> Tensor:
    """phi = 1 - angle(nose, commanded nose) / span per step: quat [B, N, 4], heading [B, 2], pitch [B] -> [B, N].

    With span the commanded rear-up pitch, phi is 0 at the level four-legged orientation and 1 at
    the commanded one; pitching past it (falling over backwards) lowers phi again.
    """
    target = commanded_nose(heading_xy, pitch)[:, None, :]
    return 1.0 - angle_between(body_axis(quat, 0), target.expand_as(quat[..., :3])) / span


def rear_progress(height: Tensor, quat: Tensor, heading_xy: Tensor, pitch: Tensor, z_low: float,
                  z_high: float, pitch_span: float) -> Tensor:
    """Eq. (26): clip[min((z - z_low) / (z_high - z_low), phi)] -> [B]."""
    _check(height, quat, heading_xy, pitch)
    rise = (height - z_low) / (z_high - z_low)
    phi = pitch_progress(quat, heading_xy, pitch, pitch_span)
    return clipped_min(final_window_mean(rise, "height"), final_window_mean(phi, "pitch progress"))


def stand_progress_go2(height: Tensor, quat: Tensor, heading_xy: Tensor, stand_height: Tensor, z_low: float,
                       z_high: float, pitch_span: float) -> Tensor:
    """ID: clip[min(1 - |z - z_stand| / (z_high - z_low), phi)] with the level nose commanded -> [B]."""
    _check(height, quat, heading_xy, stand_height)
    hold = 1.0 - (height - stand_height[:, None]).abs() / (z_high - z_low)
    phi = pitch_progress(quat, heading_xy, torch.zeros_like(stand_height), pitch_span)
    return clipped_min(final_window_mean(hold, "height"), final_window_mean(phi, "pitch progress"))


def squat_progress(height: Tensor, quat: Tensor, z_start: float, z_squat: float,
                   max_tilt: float = math.radians(60.0)) -> Tensor:
    """Eq. (27): clip[min((z0 - z) / (z0 - z*), u)] -> [B], u the pelvis uprightness."""
    _check(height, quat)
    descent = (z_start - height) / (z_start - z_squat)
    upright = uprightness(quat, max_tilt)
    return clipped_min(final_window_mean(descent, "height"), final_window_mean(upright, "uprightness"))


def stand_progress_g1(height: Tensor, quat: Tensor, z_start: float, z_squat: float,
                      max_tilt: float = math.radians(60.0)) -> Tensor:
    """ID: clip[min(1 - |z - z0| / (z0 - z*), u)] -> [B]: the pelvis held at its standing height, upright."""
    _check(height, quat)
    hold = 1.0 - (height - z_start).abs() / (z_start - z_squat)
    upright = uprightness(quat, max_tilt)
    return clipped_min(final_window_mean(hold, "height"), final_window_mean(upright, "uprightness"))


def _check(height: Tensor, quat: Tensor, heading_xy: Tensor | None = None, per_problem: Tensor | None = None) -> None:
    B, N = height.shape if height.dim() == 2 else (None, None)
    check_shape("height", height, B=B, N=N)
    check_shape("quat", quat, B=B, N=N, q=4)
    if heading_xy is not None:
        check_shape("heading", heading_xy, B=B, xy=2)
    if per_problem is not None:
        check_shape("command", per_problem, B=B)
