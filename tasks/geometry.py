"""Planar signed distances between robot shapes and obstacle circles, batched and differentiable."""
from __future__ import annotations

import torch
from torch import Tensor

_EPS = 1e-9  # keeps the norm's gradient finite where a distance is exactly zero


def smooth_norm(v: Tensor) -> Tensor:
    """Euclidean norm over the last axis with a finite gradient at the origin."""
    return torch.sqrt((v * v).sum(-1) + _EPS * _EPS)


def rectangle_point_signed_distance(center: Tensor, yaw: Tensor, half_extents: tuple[float, float],
                                    point: Tensor) -> Tensor:
    """Signed distance from a point to a yawed rectangle (negative inside).

    center [..., 2], yaw [...], point [..., 2] (broadcast) -> [...].
    """
    d = point - center
    c, s = torch.cos(yaw), torch.sin(yaw)
    local = torch.stack((c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]), dim=-1)
    q = local.abs() - torch.tensor(half_extents, dtype=point.dtype, device=point.device)
    outside = smooth_norm(q.clamp(min=0.0))
    inside = q.max(dim=-1).values.clamp(max=0.0)
    return outside + inside


def segment_point_distance(ax: Tensor, ay: Tensor, bx: Tensor, by: Tensor, px: Tensor, py: Tensor) -> Tensor:
    """Distance from the point p to the segment a-b, coordinates as separate tensors (broadcast).

    Separate x and y keep the big [B, K, T, ...] tensors free of a short trailing axis, which is
    what makes these ops slow on a CPU.
    """
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    t = ((apx * abx + apy * aby) / (abx * abx + aby * aby + _EPS)).clamp(0.0, 1.0)
    dx, dy = apx - t * abx, apy - t * aby
    return torch.sqrt(dx * dx + dy * dy + _EPS * _EPS)


def clearance_penalty(signed_distance: Tensor, margin: float) -> Tensor:
    """How far a shape reaches into the obstacle inflated by ``margin`` (0 when clear)."""
    return (margin - signed_distance).clamp(min=0.0)
