"""Task-progress metrics (eqs. 24-27) and the one definition of success.

The paper: "Unless a collision occurs, all metric components are averaged over the final 25% of the
episode ... The operator clip_[0,1] limits each metric to [0, 1]". So each component is averaged
over the final window first and the (minimum of the) averages is clipped, not the other way round.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor

from torch_proxpi.validation import check_shape

FINAL_FRACTION = 0.25  # the score is averaged over the final 25% of the episode
SUCCESS_PROGRESS = 0.9  # progress at or above this counts as a success


def final_window_mean(history: Tensor, name: str = "history") -> Tensor:
    """Mean over the last ceil(N / 4) of N steps: history [B, N, ...] -> [B, ...]."""
    if history.dim() < 2 or history.shape[1] == 0:
        raise ValueError(f"{name}: expected shape [B, N, ...] with N >= 1 steps, got {list(history.shape)}")
    steps = history.shape[1]
    return history[:, steps - math.ceil(FINAL_FRACTION * steps):].mean(dim=1)


def clipped_min(*components: Tensor, collided: Tensor | None = None) -> Tensor:
    """clip_[0,1](min_i c_i) per episode, 0 where ``collided``: components each [B], already averaged."""
    score = torch.stack(components).min(dim=0).values.clamp(0.0, 1.0)
    if collided is None:
        return score
    check_shape("collided", collided, B=score.shape[0])
    return torch.where(collided.to(torch.bool), torch.zeros_like(score), score)


def error_reduction(errors: Tensor, initial_error: Tensor, name: str = "error") -> Tensor:
    """1 - mean(e) / e^0 over the final window: errors [B, N] after each step, initial_error [B] > 0."""
    mean = final_window_mean(errors, f"{name} history")
    check_shape(f"initial {name}", initial_error, B=errors.shape[0])
    if not bool((initial_error > 0).all()):
        raise ValueError(f"initial {name}: expected every initial error > 0, got {initial_error.tolist()}")
    return 1.0 - mean / initial_error


def progress(error_history: Tensor, initial_error: Tensor, collided: Tensor) -> Tensor:
    """Eq. 24: per-episode progress in [0, 1] of the goal-reaching tasks.

    error_history [B, N]: e_p after each of the N control steps; initial_error [B]: e_p^0 (> 0);
    collided [B] bool. p = 0 on any collision, otherwise clip(1 - mean(e_p) / e_p^0, 0, 1) with the
    mean over the last ceil(N / 4) steps.
    """
    return clipped_min(error_reduction(error_history, initial_error, "e_p"), collided=collided)
