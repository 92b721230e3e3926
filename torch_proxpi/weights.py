"""Importance weights of the MPPI update (eq. 7) and their effective sample size (eq. 9).

Invalid samples: a NaN or +-inf cost gets zero weight (a -inf cost is a bug, not a bargain). When every sample of a problem is
invalid the weights of that problem are uniform and ``all_invalid`` flags it, so that the
controller can keep its nominal instead of emitting a NaN action.
"""
from __future__ import annotations

import torch
from torch import Tensor


def softmax_weights(costs: Tensor, temperature: float) -> tuple[Tensor, Tensor]:
    """costs [B, K] -> (normalised weights [B, K], all_invalid [B] bool).

    Weights are exp(-(S_k - min_j S_j) / lambda), normalised: eq. (7a). The softmax subtracts the
    largest logit, which is exactly that min-shift.
    """
    inf = float("inf")
    ranked = torch.nan_to_num(costs, nan=inf, posinf=inf, neginf=inf)
    all_invalid = torch.isinf(ranked).all(dim=-1, keepdim=True)
    # An all-invalid row gets equal logits, so the softmax is uniform in the forward pass and its
    # backward pass stays finite (zero): a softmax over all -inf logits is NaN, and masking its
    # output afterwards still sends NaN gradients back to the costs and to U_p.
    logits = torch.where(all_invalid, torch.zeros_like(ranked), ranked / -temperature)
    return torch.softmax(logits, dim=-1), all_invalid.squeeze(-1)


def effective_sample_size(weights: Tensor) -> Tensor:
    """(sum w)^2 / sum w^2 for normalised weights [B, K] -> [B], in [1, K]."""
    return 1.0 / weights.square().sum(dim=-1)


def weighted_mean(weights: Tensor, samples: Tensor) -> Tensor:
    """sum_k w_k V_k: weights [B, K], samples [B, K, T, nu] -> [B, T, nu].

    Samples with zero weight never contribute, even when they hold NaN.
    """
    finite = torch.where(weights[..., None, None] > 0, samples, 0.0)
    return torch.bmm(weights.unsqueeze(1), finite.flatten(start_dim=2)).view(samples.shape[0], *samples.shape[2:])
