"""ProxPI with a proximal weight that shrinks with the prior's distance from the carried nominal.

Rule, per problem and per update:

    alpha_t = min(alpha, 4 * tolerance / ||U_p - U^-||^2)

Why (Sec. III-D): in the local model S(V) = S* + 1/2 ||V - U*||_H^2 the proximal term moves the fixed
point to U_dagger - U* = (H + 2 alpha I)^-1 2 alpha (U_p - U*) (eq. 22). Along an eigendirection with
curvature h and prior displacement d, the task-cost excess it leaves is 1/2 h b^2 d^2 with
b = 2 alpha / (h + 2 alpha) (eq. 23), and over every h >= 0 that is at most alpha d^2 / 4 (the maximum,
at h = 2 alpha). So whatever the task's unknown curvature, the excess S(U_dagger) - S* is at most
alpha ||U_p - U*||^2 / 4, and the rule keeps it below ``tolerance``. U* is unknown; the carried nominal
U^- is the controller's own estimate of it, so the rule measures the prior against that.

An aligned prior (close to the nominal) keeps the full base weight and so its faster contraction
(a smaller a_i in eq. 23); a mismatched one is down-weighted as 1/distance^2, so its pull on the nominal
stays within a few temperatures however large the base weight. The weight is a statistic of the update,
not a differentiable part of it: gradients reach U_p through ||V - U_p||^2 at the chosen alpha_t.
"""
from __future__ import annotations

from typing import Optional

import torch
from torch import Tensor

from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.schemes.base import Scheme, require_prior
from torch_proxpi.validation import check_non_negative, check_positive


class AdaptiveProxPI(Scheme):
    """Nominal-centred sampling; cost S' = S + alpha_t ||V - U_p||^2 with alpha_t of the rule above.

    alpha: the base (largest) weight; alpha = 0 is vanilla MPPI.
    tolerance: the task-cost excess the prior may leave at the fixed point, in cost units
    (the configs use the run's temperature lambda: differences below it barely move the weights).
    """

    def __init__(self, alpha: float = 1.0, tolerance: float = 0.1):
        super().__init__()
        self.alpha = check_non_negative("alpha", alpha)
        self.tolerance = check_positive("tolerance", tolerance)
        self._nominal: Optional[Tensor] = None  # U^- of the update in progress
        self.last_alpha: Optional[Tensor] = None  # [B] alpha_t of the latest update

    def reset(self) -> None:
        self._nominal = None
        self.last_alpha = None

    def propose(self, nominal: Tensor, prior: Optional[PriorPlan], noise: Tensor, sigma: Tensor) -> Tensor:
        self._nominal = nominal.detach()
        return super().propose(nominal, prior, noise, sigma)

    def weight(self, prior: Tensor) -> Tensor:
        """alpha_t [B] for U_p [B, T, nu] against the nominal of the update in progress."""
        if self._nominal is None or self._nominal.shape != prior.shape:
            got = None if self._nominal is None else list(self._nominal.shape)
            raise ValueError(f"AdaptiveProxPI measures U_p {list(prior.shape)} against the nominal its propose() "
                             f"received, got {got}: call propose before objective")
        distance = (prior.detach() - self._nominal).square().sum(dim=(-2, -1))
        return torch.clamp(4.0 * self.tolerance / distance, max=self.alpha)  # distance 0: the base weight

    def objective(self, costs: Tensor, samples: Tensor, prior: Optional[PriorPlan]) -> Tensor:
        if self.alpha == 0.0:
            return costs
        actions = require_prior(self, prior).actions
        alpha = self.weight(actions)
        self.last_alpha = alpha
        deviation = samples - actions.unsqueeze(1)
        return costs + alpha[:, None] * deviation.square().sum(dim=(-2, -1))

    def hyperparameters(self) -> dict:
        return {"alpha": self.alpha, "tolerance": self.tolerance}
