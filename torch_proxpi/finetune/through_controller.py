"""Closed-loop MPPI steps whose improved nominal stays differentiable in the prior's parameters.

ProxPI's prior enters only through the cost alpha ||V - U_p||^2, so its update
U_next = sum_k w_k(U_p) V_k is differentiable in U_p (and so in the prior's parameters) while the
sample costs S_k are constants: they may come from MuJoCo, which has no gradient. The sample costs are
therefore always evaluated on detached samples with autograd off; whatever else depends on U_p (the
proximal term, a warm-start's sample centre) keeps its graph.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import torch
from torch import Tensor

from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Scene
from torch_proxpi.mppi import MPPI
from torch_proxpi.prior_plan import plan_of
from torch_proxpi.shift import shift_nominal

SampleCost = Callable[[Tensor, Tensor], Tensor]  # (state [B, nx], V [B, K, T, nu]) -> S [B, K], no gradient needed


@dataclass(frozen=True)
class ControllerOutput:
    """One replan. ``nominal`` and ``prior`` carry the autograd graph to the prior's parameters
    (when autograd is on); ``action`` is what the plant executes, detached."""

    action: Tensor  # [B, nu]
    nominal: Tensor  # U_next [B, T, nu], the improved sequence before the shift
    prior: Tensor  # U_p [B, T, nu]
    info: dict  # MPPI.improve's info (ess, weights, costs, objective, samples, all_invalid)


class ThroughController:
    """Steps ``controller`` in closed loop on ``prior``'s plans, like ``MPPI.forward``, but returns the
    improved nominal with its gradient path to the prior. The controller keeps its own state: its carried
    nominal (detached and shifted after every step) and its noise generators.
    """

    def __init__(self, controller: MPPI, prior: Prior, sample_cost: SampleCost):
        self.controller = controller
        self.prior = prior
        self.sample_cost = sample_cost

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        """Start B episodes: the controller's zero nominal and per-seed noise, the prior's history."""
        self.controller.reset(batch_size, seeds=list(seeds))
        self.prior.reset(batch_size, list(seeds))

    def step(self, state: Tensor, scene: Scene, advance: bool = True) -> ControllerOutput:
        """Improve the carried nominal from ``state`` under the prior's plan for it.

        advance: shift the carried nominal afterwards (False evaluates one update without moving on;
        the noise generators advance either way).
        """
        if self.controller.nominal is None:
            raise ValueError("call reset(batch_size, seeds) before the first step")
        plan = plan_of(self.prior, state, scene, self.controller.scheme.needs_log_prob)

        def cost_fn(samples: Tensor) -> Tensor:
            with torch.no_grad():
                return self.sample_cost(state, samples.detach())

        improved, info = self.controller.improve(cost_fn, self.controller.nominal, plan, self.controller.generators)
        if advance:
            self.controller.nominal = shift_nominal(improved.detach())
        return ControllerOutput(improved[:, 0].detach(), improved, plan.actions, info)

