"""Body axes and posture measures from base quaternions, batched in torch (shared by the costs and the metrics).

Quaternions are MuJoCo's (w, x, y, z), world from body. The nose is the body x-axis, the up-axis
the body z-axis; the heading is the nose projected on the floor. Inputs may have any leading shape.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor


def body_axis(quat: Tensor, axis: int) -> Tensor:
    """The body's ``axis`` (0: x, 1: y, 2: z) in world coordinates: quat [..., 4] -> [..., 3]."""
    w, x, y, z = quat.unbind(-1)
    if axis == 0:
        return torch.stack((1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)), dim=-1)
    if axis == 1:
        return torch.stack((2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)), dim=-1)
    if axis == 2:
        return torch.stack((2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)), dim=-1)
    raise ValueError(f"axis: expected 0 (x), 1 (y) or 2 (z), got {axis}")


def heading(quat: Tensor) -> Tensor:
    """Unit nose direction in the floor plane, [..., 2] (the body x-axis when level)."""
    nose = body_axis(quat, 0)[..., :2]
    return nose / nose.norm(dim=-1, keepdim=True).clamp_min(1e-9)


def commanded_nose(heading_xy: Tensor, pitch: Tensor) -> Tensor:
    """The nose direction pitched up by ``pitch`` [rad] above ``heading_xy``: [..., 2], [...] -> [..., 3]."""
    return torch.cat((heading_xy * torch.cos(pitch)[..., None], torch.sin(pitch)[..., None]), dim=-1)


def angle_between(a: Tensor, b: Tensor) -> Tensor:
    """Angle [rad] between unit vectors a, b [..., 3] (atan2 form: accurate near 0 and pi)."""
    return torch.atan2(torch.linalg.cross(a, b, dim=-1).norm(dim=-1), (a * b).sum(-1))


def tilt(quat: Tensor) -> Tensor:
    """Angle [rad] of the body up-axis from the world vertical: quat [..., 4] -> [...]."""
    up = body_axis(quat, 2)
    return torch.atan2(up[..., :2].norm(dim=-1), up[..., 2])


def uprightness(quat: Tensor, max_tilt: float = math.radians(60.0)) -> Tensor:
    """u of eq. (27) from the vertical component of the up-axis: 1 upright, 0 at ``max_tilt`` or beyond,
    linear in that component (cos tilt) in between."""
    floor = math.cos(max_tilt)
    return ((body_axis(quat, 2)[..., 2] - floor) / (1.0 - floor)).clamp(0.0, 1.0)
