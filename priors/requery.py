"""How a prior is executed: re-queried at every replan, or its last plan shifted and re-drawn every H steps.

``prior.requery_every=H`` wraps any prior. H = 1 (the default) hands the controller a fresh query at every
control step, so a state-feedback prior follows every correction the controller made to the plant. H > 1 is
LeRobot's ``n_action_steps``: a problem's plan is queried, then shifted one step per control period (the
executed step dropped, the last action held, as the receding-horizon shift does) and queried afresh once
H control steps have passed. Between queries the plan is open loop: the prior does not see the state.

The wrapped prior is queried on the whole batch whenever some problem is due (a batched network answers all
rows at once); only the due problems take the fresh rows. Problems reset together are due together.
"""
from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor, nn

from torch_proxpi.shift import shift_nominal
from torch_proxpi.contract.prior import Prior, episode_info, has_episode_memory, uses_planning_model
from torch_proxpi.contract.task import Scene


def check_requery_every(requery_every) -> int:
    if isinstance(requery_every, bool) or not isinstance(requery_every, int) or requery_every < 1:
        raise ValueError(f"prior.requery_every={requery_every!r}, expected a positive integer number of control "
                         f"steps (1: re-query the prior at every replan)")
    return requery_every


class RequeriedPrior(nn.Module):
    """``prior`` queried every ``requery_every`` control steps per problem, its plan shifted in between."""

    def __init__(self, prior: Prior, requery_every: int):
        super().__init__()
        self.prior = prior
        self.requery_every = check_requery_every(requery_every)
        self.horizon, self.action_dim = prior.horizon, prior.action_dim
        self.source_files = tuple(prior.source_files)
        self.episode_memory = self.requery_every > 1 or has_episode_memory(prior)  # it carries the last plan
        self.uses_planning_model = uses_planning_model(prior)
        self._plan: Tensor | None = None
        self._age: Tensor | None = None  # [B] control steps since each problem's plan was queried
        self.queries = 0  # calls of the wrapped prior since reset

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        self.prior.reset(batch_size, seeds)
        self._plan, self._age, self.queries = None, None, 0

    def forward(self, state: Tensor, scene: Scene) -> Tensor:
        """state [B, nx] -> U_p [B, T, nu]: fresh rows for the due problems, the shifted last plan for the rest."""
        if self._plan is not None and self._plan.shape[0] != state.shape[0]:
            raise ValueError(f"state: {state.shape[0]} problems, but the carried plan has {self._plan.shape[0]}; "
                             f"call reset(batch_size, seeds) first")
        if self._plan is None:
            plan = self.prior(state, scene)
            self.queries += 1
            self._age = torch.zeros(state.shape[0], dtype=torch.long, device=state.device)
        else:
            self._age = self._age + 1
            due = self._age >= self.requery_every
            plan = shift_nominal(self._plan, "last")
            if due.any():
                plan = torch.where(due[:, None, None], self.prior(state, scene), plan)
                self.queries += 1
                self._age = torch.where(due, 0, self._age)
        self._plan = plan.detach()
        return plan

    def log_prob(self, state: Tensor, scene: Scene, samples: Tensor) -> Tensor:
        """The wrapped prior's likelihood of the samples from the current state (a policy's, not the carried plan's)."""
        return self.prior.log_prob(state, scene, samples)

    def episode_info(self) -> dict:
        return {**episode_info(self.prior), "queries": self.queries}


def requeried(prior: Prior, requery_every: int) -> Prior:
    """``prior`` itself at H = 1 (nothing changes), else wrapped; Residual-MPPI's log_prob only where it has one."""
    if check_requery_every(requery_every) == 1:
        return prior
    wrapper = RequeriedPrior(prior, requery_every)
    if not callable(getattr(prior, "log_prob", None)):
        wrapper.log_prob = None  # has_log_prob() must see what the wrapped prior offers
    return wrapper
