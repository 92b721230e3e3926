"""The receding-horizon shift: one function, because this is where MPPI bugs cluster."""
from __future__ import annotations

import torch
from torch import Tensor


def shift_nominal(nominal: Tensor, fill: str | Tensor = "last") -> Tensor:
    """Drop the executed first step of ``nominal [B, T, nu]`` and append a new last step.

    fill: "last" repeats the final control, "zero" appends zeros, or a tensor [B, nu] / [nu].
    Returns a new tensor; the input is never modified (no wrap-around, no aliasing).
    """
    if nominal.dim() != 3:
        raise ValueError(f"nominal must be [B, T, nu], got shape {tuple(nominal.shape)}")
    if isinstance(fill, Tensor):
        tail = fill.to(nominal).expand(nominal.shape[0], nominal.shape[2])
    elif fill == "last":
        tail = nominal[:, -1]
    elif fill == "zero":
        tail = torch.zeros_like(nominal[:, -1])
    else:
        raise ValueError(f"fill must be 'last', 'zero' or a tensor, got {fill!r}")
    return torch.cat([nominal[:, 1:], tail.unsqueeze(1)], dim=1)
