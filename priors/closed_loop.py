"""A state-feedback policy turned into a prior control sequence over the MPC horizon.

The paper rolls the SAC policy out in closed loop through the planning model at every
replan: u_t = mean pi(obs(x_t, scene)), x_{t+1} = f(x_t, u_t).
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Callable, Protocol

import torch
from torch import Tensor, nn

from torch_proxpi.contract.task import Dynamics, Scene


class StochasticPolicy(Protocol):
    """What the horizon prior needs from a policy (a :class:`TanhGaussianActor` is one)."""

    action_dim: int

    def __call__(self, obs: Tensor) -> Tensor:
        """obs [..., n_obs] -> deterministic action [..., nu]."""

    def log_prob(self, obs: Tensor, action: Tensor) -> Tensor:
        """obs [..., n_obs], action [..., nu] -> [...]."""


Observation = Callable[[Tensor, Scene], Tensor]  # state [B, ..., nx], scene of B problems -> obs [B, ..., n_obs]


class ClosedLoopPolicyPrior(nn.Module):
    """U_p [B, T, nu] from rolling ``policy`` through ``dynamics`` for ``horizon`` steps."""

    def __init__(self, policy: StochasticPolicy, dynamics: Dynamics, observation: Observation, horizon: int,
                 source_files: Sequence[Path] = ()):
        super().__init__()
        if horizon < 1:
            raise ValueError(f"horizon={horizon}, expected a positive number of steps")
        self.policy = policy
        self.dynamics = dynamics
        self.observation = observation
        self.horizon = int(horizon)
        self.action_dim = policy.action_dim
        self.source_files = tuple(Path(p) for p in source_files)

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        """Stateless: every replan rolls the policy out afresh."""

    def forward(self, state: Tensor, scene: Scene) -> Tensor:
        """state [B, nx] -> the policy's mean actions along its own predicted states, [B, T, nu]."""
        _check_problem(state, scene)
        actions = []
        for _ in range(self.horizon):
            action = self.policy(self.observation(state, scene)).to(state.dtype)
            actions.append(action)
            state = self.dynamics.step(state, action)
        return torch.stack(actions, dim=1)

    def log_prob(self, state: Tensor, scene: Scene, samples: Tensor) -> Tensor:
        """sum_t log pi(v_t | x_t) along the states each sample produces: samples V [B, K, T, nu] -> [B, K]."""
        _check_problem(state, scene)
        if samples.ndim != 4 or samples.shape[0] != state.shape[0] or samples.shape[-1] != self.action_dim:
            raise ValueError(
                f"samples have shape {tuple(samples.shape)}, expected [B={state.shape[0]}, K, T, nu={self.action_dim}]"
            )
        batch, num_samples, steps, _ = samples.shape
        state = state.unsqueeze(1).expand(batch, num_samples, state.shape[-1])
        total = samples.new_zeros(batch, num_samples)
        for t in range(steps):
            action = samples[:, :, t]
            total = total + self.policy.log_prob(self.observation(state, scene), action).to(total.dtype)
            state = self.dynamics.step(state, action)
        return total


def _check_problem(state: Tensor, scene: Scene) -> None:
    if state.ndim != 2:
        raise ValueError(f"state has shape {tuple(state.shape)}, expected [B, nx]")
    scene.check_batch(state.shape[0])
