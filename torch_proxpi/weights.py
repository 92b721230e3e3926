"""Importance weights of the MPPI update (eq. 7) and their effective sample size (eq. 9).

Invalid samples: a NaN or +-inf cost gets zero weight. When every sample of a problem is
invalid the weights of that problem are uniform and ``all_invalid`` flags it, so that the
controller can keep its nominal instead of emitting a NaN action.
"""
from __future__ import annotations

import torch
from torch import Tensor


def softmax_weights(costs: Tensor, temperature: float) -> tuple[Tensor, Tensor]:
    """costs [B, K] -> (normalised weights [B, K], all_invalid [B] bool).

    Weights are exp(-(S_k - min_j S_j) / lambda), normalised: the min-shift of eq. (7a).
    """
    valid = torch.isfinite(costs)
    all_invalid = ~valid.any(dim=-1)
    safe = torch.where(valid, costs, torch.zeros_like(costs))
    big = torch.finfo(costs.dtype).max
    shifted = safe - torch.where(valid, safe, torch.full_like(safe, big)).amin(dim=-1, keepdim=True)
    unnormalised = torch.where(valid, torch.exp(-shifted / temperature), torch.zeros_like(costs))
    uniform = torch.full_like(costs, 1.0 / costs.shape[-1])
    unnormalised = torch.where(all_invalid.unsqueeze(-1), uniform, unnormalised)
    return unnormalised / unnormalised.sum(dim=-1, keepdim=True), all_invalid


def effective_sample_size(weights: Tensor) -> Tensor:
    """(sum w)^2 / sum w^2 for normalised weights [B, K] -> [B], in [1, K]."""
    return 1.0 / weights.square().sum(dim=-1)


def weighted_mean(weights: Tensor, samples: Tensor) -> Tensor:
    """sum_k w_k V_k: weights [B, K], samples [B, K, T, nu] -> [B, T, nu].

    Samples with zero weight never contribute, even when they hold NaN.
    """
    finite = torch.where(weights[..., None, None] > 0, samples, torch.zeros_like(samples))
    return torch.einsum("bk,bktu->btu", weights, finite)
