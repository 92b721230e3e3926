"""Half the samples around the nominal, half around the prior, pooled without reweighting."""
from __future__ import annotations

from typing import Optional

import torch
from torch import Tensor

from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.schemes.base import Scheme, Update, elite_count, require_prior, split_counts
from torch_proxpi.weights import softmax_weights, weighted_mean


def mixture_centres(nominal: Tensor, prior: Tensor, samples: int) -> Tensor:
    """[B, K, T, nu] centres: the first ceil(K/2) at the nominal, the rest at the prior."""
    at_nominal = split_counts(samples)
    return torch.cat([
        nominal.unsqueeze(1).expand(-1, at_nominal, -1, -1),
        prior.unsqueeze(1).expand(-1, samples - at_nominal, -1, -1),
    ], dim=1)


class Mixture(Scheme):
    """K/2 samples at U and K/2 at U_p (Power & Berenson; Kurtz & Burdick), task cost only."""

    def propose(self, nominal: Tensor, prior: Optional[PriorPlan], noise: Tensor, sigma: Tensor) -> Tensor:
        centres = mixture_centres(nominal, require_prior(self, prior).actions, noise.shape[1])
        return centres + noise * sigma


class MixtureElite(Mixture):
    """Mixture pool, but only the lowest-cost elite fraction is averaged (with MPPI weights)."""

    def __init__(self, elite_fraction: float = 0.25):
        super().__init__()
        if not 0.0 < elite_fraction <= 1.0:
            raise ValueError(f"elite_fraction must be in (0, 1], got {elite_fraction}")
        self.elite_fraction = elite_fraction

    def update(self, nominal: Tensor, samples: Tensor, objective: Tensor, temperature: float) -> Update:
        elites = elite_count(objective.shape[1], self.elite_fraction)
        # A NaN objective ranks as the worst sample, never as an elite.
        ranked = torch.nan_to_num(objective, nan=float("inf"))
        threshold = ranked.topk(elites, dim=1, largest=False).values[:, -1:]
        elite_objective = torch.where(ranked <= threshold, ranked, torch.full_like(ranked, float("inf")))
        weights, all_invalid = softmax_weights(elite_objective, temperature)
        return Update(weighted_mean(weights, samples), weights, all_invalid)

    def hyperparameters(self) -> dict:
        return {"elite_fraction": self.elite_fraction}
