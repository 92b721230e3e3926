"""The contract between a task, its priors, the controller and the episode runner.

A task owns three things, all batched over ``B`` independent problems (seeds):

* an :class:`Env`, the plant that is actually stepped (MuJoCo for the simulated
  platforms, the FR3 through ``hardware/`` on the robot);
* a :class:`PlanningModel`, which the controller rolls sampled control sequences
  ``V [B, K, T, nu]`` through to get predicted states;
* a batched cost on those predictions, ``S [B, K]``.

The controller never sees any of this: the runner turns them into one
``cost_fn(V) -> S`` per replan.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol, Sequence

import torch
from torch import Tensor


@dataclass(frozen=True)
class Scene:
    """Per-problem geometry of an episode: what the cost and the prior's observation need.

    goal:      [B, 2] target position in the world (nav2d) or task space (reach2d).
    obstacles: [B, M, 3] circles (x, y, radius) in the world plane; M = 0 in distribution.
    """

    goal: Tensor
    obstacles: Tensor

    def to(self, device: torch.device | str, dtype: torch.dtype | None = None) -> "Scene":
        return Scene(self.goal.to(device, dtype), self.obstacles.to(device, dtype))


class Dynamics(Protocol):
    """One control period of the plant as batched, differentiable torch: x' = f(x, u)."""

    def step(self, state: Tensor, action: Tensor) -> Tensor:
        """state [..., nx], action [..., nu] -> next state [..., nx]."""


class PlanningModel(Protocol):
    """Predicts the states a batch of control sequences produces from the current states."""

    def rollout(self, state: Tensor, actions: Tensor) -> Tensor:
        """state [B, nx], actions [B, K, T, nu] -> states [B, K, T, nx], the state after each step."""


class Env(ABC):
    """The plant: B episodes stepped together, one per seed."""

    scene: Scene

    @property
    @abstractmethod
    def batch_size(self) -> int: ...

    @abstractmethod
    def reset(self) -> Tensor:
        """Start every episode from its seed's initial state; returns state [B, nx]."""

    @abstractmethod
    def step(self, action: Tensor) -> Tensor:
        """Apply action [B, nu] for one control period; returns state [B, nx]."""

    @abstractmethod
    def state(self) -> Tensor:
        """Current state [B, nx] in the layout the planning model and cost use."""

    @abstractmethod
    def collided(self) -> Tensor:
        """[B] bool: has episode b touched an obstacle (from MuJoCo contacts) so far."""

    @abstractmethod
    def position_error(self) -> Tensor:
        """[B] task-space distance to the goal now (e_p of eq. 24)."""


class Task(ABC):
    """A platform: how to build its plant, its planning model and its cost."""

    name: str
    action_dim: int
    control_dt: float
    episode_steps: int

    @abstractmethod
    def action_bounds(self) -> tuple[Tensor, Tensor]:
        """(low [nu], high [nu]) of the admissible actions."""

    @abstractmethod
    def make_env(self, seeds: Sequence[int], ood: bool) -> Env: ...

    @abstractmethod
    def dynamics(self) -> Dynamics:
        """The torch-native twin of the plant (differentiable, any device)."""

    @abstractmethod
    def make_planning_model(self, env: Env, backend: str) -> PlanningModel:
        """backend: "torch" (the twin) or "mujoco" (``mujoco.rollout`` on the plant's model)."""

    @abstractmethod
    def cost(self, state: Tensor, states: Tensor, actions: Tensor, scene: Scene) -> Tensor:
        """Task cost S [B, K] of predicted states [B, K, T, nx] under actions [B, K, T, nu]."""

    @abstractmethod
    def residual_cost(self, state: Tensor, states: Tensor, actions: Tensor, scene: Scene) -> Tensor:
        """Only the requirement the prior never saw (the obstacle term), for Residual-MPPI."""

    @abstractmethod
    def observation(self, state: Tensor, goal: Tensor) -> Tensor:
        """Policy input of the learned prior: state [..., nx], goal [..., 2] -> obs [..., n_obs]."""
