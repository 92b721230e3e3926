"""Input checks with messages that name the bad value and what was expected."""
from __future__ import annotations

from typing import Optional, Sequence

import torch
from torch import Tensor


def check_tensor(name: str, value: object, shape: Sequence[Optional[int]], dtype: torch.dtype,
                 device: torch.device) -> Tensor:
    """Raise ValueError unless ``value`` is a tensor of this shape (None: any size), dtype and device."""
    expected = "[" + ", ".join("B" if n is None else str(n) for n in shape) + "]"
    if not isinstance(value, Tensor):
        raise ValueError(f"{name} must be a torch.Tensor of shape {expected}, got {type(value).__name__}")
    if value.dim() != len(shape) or any(n is not None and n != m for n, m in zip(shape, value.shape)):
        raise ValueError(f"{name} has shape {list(value.shape)}, expected {expected}")
    if value.dtype != dtype:
        raise ValueError(f"{name} has dtype {value.dtype}, expected {dtype} (the controller's dtype)")
    if value.device.type != device.type or (device.index is not None and value.device.index != device.index):
        raise ValueError(f"{name} is on device {value.device}, expected {device} (the controller's device)")
    return value


def check_positive(name: str, value: float) -> float:
    if not value > 0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return float(value)


def check_non_negative(name: str, value: float) -> float:
    if not value >= 0:
        raise ValueError(f"{name} must be >= 0, got {value}")
    return float(value)


def check_shape(name: str, tensor: Tensor, **dims: int | None) -> None:
    """Raise ValueError unless ``tensor`` has one axis per keyword, sized as given (None: any size).

    ``check_shape("actions", a, B=50, K=None, T=None, nu=3)`` fails on a [50, 64, 20, 2] tensor with
    "actions: expected shape [B=50, K, T, nu=3], got [50, 64, 20, 2]".
    """
    shape = tuple(tensor.shape)
    sizes = tuple(dims.values())
    ok = len(shape) == len(sizes) and all(s is None or s == n for s, n in zip(sizes, shape))
    if not ok:
        expected = ", ".join(k if s is None else f"{k}={s}" for k, s in dims.items())
        raise ValueError(f"{name}: expected shape [{expected}], got {list(shape)}")
