"""GPC-CEM (Brudermueller et al. 2026): CEM whose pool mixes nominal and prior samples.

Half the samples come from the prior (here: the shared learned prior U_p with the base
sigma), half from the CEM distribution around the nominal. The lowest-cost candidate is
executed and carried as the next nominal, and the CEM spread contracts onto the elites.
It forms no softmax weights: ``weights`` marks the elites uniformly (ESS = elite count).
"""
from __future__ import annotations

from typing import Optional

import torch
from torch import Tensor

from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.schemes.base import Scheme, Update, elite_count, require_prior, split_counts
from torch_proxpi.schemes.mixture import mixture_centres


class GPCCEM(Scheme):
    def __init__(self, elite_fraction: float = 0.1, smoothing: float = 0.5, min_std_fraction: float = 0.5):
        super().__init__()
        if not 0.0 < elite_fraction <= 1.0:
            raise ValueError(f"elite_fraction must be in (0, 1], got {elite_fraction}")
        if not 0.0 < smoothing <= 1.0:
            raise ValueError(f"smoothing must be in (0, 1], got {smoothing}")
        if not 0.0 < min_std_fraction <= 1.0:
            raise ValueError(f"min_std_fraction must be in (0, 1], got {min_std_fraction}")
        self.elite_fraction = elite_fraction
        self.smoothing = smoothing
        self.min_std_fraction = min_std_fraction
        self.std: Optional[Tensor] = None  # [B, nu] spread of the nominal half, per problem
        self._sigma: Optional[Tensor] = None

    def reset(self) -> None:
        self.std = None

    def propose(self, nominal: Tensor, prior: Optional[PriorPlan], noise: Tensor, sigma: Tensor) -> Tensor:
        batch, samples = noise.shape[:2]
        if self.std is None or self.std.shape[0] != batch:
            self.std = sigma.expand(batch, -1).clone()
        self._sigma = sigma
        at_nominal = split_counts(samples)
        spread = torch.cat([
            self.std[:, None, None, :].expand(-1, at_nominal, 1, -1),
            sigma.expand(batch, samples - at_nominal, 1, -1),
        ], dim=1)
        return mixture_centres(nominal, require_prior(self, prior).actions, samples) + noise * spread

    def update(self, nominal: Tensor, samples: Tensor, objective: Tensor, temperature: float) -> Update:
        batch, count = objective.shape
        ranked = torch.nan_to_num(objective, nan=float("inf"))
        all_invalid = ~torch.isfinite(ranked).any(dim=1)
        elites = ranked.topk(elite_count(count, self.elite_fraction), dim=1, largest=False).indices
        elite_samples = samples.gather(1, elites[:, :, None, None].expand(-1, -1, *samples.shape[2:]))
        best = elite_samples[:, 0]

        # Contract the spread onto the elites: their std per action dim, pooled over time.
        elite_std = elite_samples.std(dim=1, unbiased=False).mean(dim=1) if elites.shape[1] > 1 else self.std
        blended = (1.0 - self.smoothing) * self.std + self.smoothing * elite_std
        floor = self.min_std_fraction * self._sigma
        self.std = torch.maximum(torch.minimum(blended, self._sigma.expand_as(blended)), floor).detach()

        weights = torch.zeros_like(ranked).scatter(1, elites, 1.0 / elites.shape[1])
        return Update(best, weights, all_invalid)

    def hyperparameters(self) -> dict:
        return {"elite_fraction": self.elite_fraction, "smoothing": self.smoothing,
                "min_std_fraction": self.min_std_fraction}
