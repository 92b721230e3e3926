"""A prior-injection scheme is three hooks around one MPPI update.

    propose(nominal, prior, noise, sigma) -> samples V [B, K, T, nu]    sampling side
    objective(costs, samples, prior)      -> S' [B, K]                  cost side
    update(nominal, samples, S', lam)     -> Update                     how V and S' become U_next

The defaults are vanilla MPPI: sample around the nominal, score with the task cost,
take the min-shifted softmax-weighted mean (eq. 7).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from torch import Tensor, nn

from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.weights import softmax_weights, weighted_mean


@dataclass
class Update:
    nominal: Tensor  # [B, T, nu] the improved sequence, executed from its first step
    weights: Tensor  # [B, K] normalised weight each sample carried into it
    all_invalid: Tensor  # [B] bool, no sample had a finite objective
    #: the S' the weights came from, where the update itself completed it (a weight that depends on lambda)
    objective: Optional[Tensor] = None


def softmax_update(samples: Tensor, objective: Tensor, temperature: float) -> Update:
    weights, all_invalid = softmax_weights(objective, temperature)
    return Update(weighted_mean(weights, samples), weights, all_invalid)


class Scheme(nn.Module):
    """Vanilla MPPI; subclasses override the hooks where their prior enters."""

    #: the runner must hand this scheme a prior (vanilla ignores it)
    uses_prior: bool = True
    #: the prior must come as a PriorPlan with ``log_prob``
    needs_log_prob: bool = False
    #: the runner scores samples with the task's residual cost instead of its full cost
    uses_residual_cost: bool = False
    #: propose() reads the prior (samples around it); False lets the controller query the prior beside
    #: the sample rollout, since the prior enters only after the cost (MPPI.improve with a PriorQuery)
    proposal_reads_prior: bool = True
    #: the update is a softmax-weighted mean, so info["ess"] measures it; False (GPC-CEM executes
    #: its best candidate: one-hot weights, ESS 1 by construction) means a report shows n/a
    forms_softmax_weights: bool = True

    def reset(self) -> None:
        """Forget any state carried across updates (start of an episode)."""

    def propose(self, nominal: Tensor, prior: Optional[PriorPlan], noise: Tensor, sigma: Tensor) -> Tensor:
        return nominal.unsqueeze(1) + noise * sigma

    def objective(self, costs: Tensor, samples: Tensor, prior: Optional[PriorPlan]) -> Tensor:
        return costs

    def update(self, nominal: Tensor, samples: Tensor, objective: Tensor, temperature: float) -> Update:
        return softmax_update(samples, objective, temperature)

    def update_statistics(self) -> dict[str, Tensor]:
        """Per-problem [B] values the latest update chose (AdaptiveProxPI: alpha_t), for the run's record."""
        return {}

    def extra_repr(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.hyperparameters().items())

    def hyperparameters(self) -> dict:
        return {}


def require_prior(scheme: Scheme, prior: Optional[PriorPlan]) -> PriorPlan:
    if prior is None:
        raise ValueError(f"{type(scheme).__name__} injects a prior: pass prior=U_p [B, T, nu], got None")
    return prior


def split_counts(samples: int) -> int:
    """How many of K samples a half-and-half scheme centres on the nominal (the rest on the prior)."""
    if samples < 2:
        raise ValueError(f"a mixture of nominal and prior samples needs K >= 2, got K={samples}")
    return (samples + 1) // 2


def elite_count(samples: int, fraction: float) -> int:
    return max(1, round(fraction * samples))
