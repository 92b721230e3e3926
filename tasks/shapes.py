"""Shape checks that name the offending argument, the expected layout and what arrived."""
from __future__ import annotations

from torch import Tensor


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
