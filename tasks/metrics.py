"""Task-progress metric of the low-DoF platforms (eq. 24, ``eq:progress_lowdof``)."""
from __future__ import annotations

import math

import torch
from torch import Tensor

from torch_proxpi.tasks.shapes import check_shape

FINAL_FRACTION = 0.25  # the score is averaged over the final 25% of the episode


def progress(error_history: Tensor, initial_error: Tensor, collided: Tensor) -> Tensor:
    """Per-episode progress p in [0, 1].

    error_history [B, N]: e_p after each of the N control steps; initial_error [B]: e_p^0 (> 0);
    collided [B] bool. p = 0 on any collision, otherwise clip(1 - e_p / e_p^0, 0, 1) averaged over
    the last ceil(N / 4) steps.
    """
    if error_history.dim() != 2 or error_history.shape[1] == 0:
        raise ValueError(f"error_history: expected shape [B, N] with N >= 1, got {list(error_history.shape)}")
    B, N = error_history.shape
    check_shape("initial_error", initial_error, B=B)
    check_shape("collided", collided, B=B)
    if not bool((initial_error > 0).all()):
        raise ValueError(f"initial_error: expected every e_p^0 > 0, got {initial_error.tolist()}")
    final = error_history[:, N - math.ceil(FINAL_FRACTION * N):]
    score = (1.0 - final / initial_error[:, None]).clamp(0.0, 1.0).mean(dim=1)
    return torch.where(collided.to(torch.bool), torch.zeros_like(score), score)
