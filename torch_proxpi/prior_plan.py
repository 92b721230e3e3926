"""What a prior hands the controller at one replan."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from torch import Tensor

from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Scene


@dataclass(frozen=True)
class PriorPlan:
    """A prior's control sequence, optionally with its likelihood of other sequences.

    actions:  U_p [B, T, nu].
    log_prob: V [B, K, T, nu] -> [B, K], the prior's log-likelihood of each sample
              (Residual-MPPI needs it; the other schemes use only ``actions``).
    """

    actions: Tensor
    log_prob: Optional[Callable[[Tensor], Tensor]] = None


@dataclass(frozen=True)
class PriorQuery:
    """The prior's plan from ``state``, not yet computed: ``MPPI.improve`` runs it where its scheme allows,
    beside the sample rollout when the scheme reads the prior only in its cost (ProxPI).

    with_log_prob: the plan carries the prior's likelihood (the scheme needs one).
    """

    prior: Prior
    state: Tensor
    scene: Scene
    with_log_prob: bool = False

    def __call__(self) -> PriorPlan:
        return plan_of(self.prior, self.state, self.scene, self.with_log_prob)


def plan_of(prior: Prior, state: Tensor, scene: Scene, with_log_prob: bool) -> PriorPlan:
    """The prior's plan from the current state; with its likelihood when the scheme needs one."""
    actions = prior(state, scene)
    if not with_log_prob:
        return PriorPlan(actions)
    return PriorPlan(actions, lambda samples: prior.log_prob(state, scene, samples))
