"""What the two low-DoF MuJoCo tasks share: config handling, the batched plant and input checks."""
from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import mujoco
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.tasks.base import Env, PlanningModel, Scene, Task
from torch_proxpi.tasks.mujoco_env import MujocoBatchEnv, substeps_per_control
from torch_proxpi.tasks.planning import check_rollout_inputs, make_planning_model
from torch_proxpi.tasks.shapes import check_shape


class Problem(Protocol):
    start: np.ndarray  # initial qpos
    goal: np.ndarray  # [2]
    obstacles: np.ndarray  # [M, 3]


class PlanarMujocoTask(Task):
    """A planar task whose plant is one MJCF per seed (the seed decides where the OOD obstacle is)."""

    state_dim: int

    def __init__(self, control_dt: float, physics_dt: float, episode_steps: int, ood: bool,
                 controller_defaults: Mapping[str, Any] | None):
        self.control_dt = float(control_dt)
        self.physics_dt = float(physics_dt)
        self.episode_steps = int(episode_steps)
        self.ood = bool(ood)
        self.controller_defaults = dict(controller_defaults or {})
        if self.episode_steps < 1:
            raise ValueError(f"episode_steps: expected >= 1, got {episode_steps}")
        empty = mujoco.MjModel.from_xml_string(self.mjcf(np.zeros((0, 3))))
        self.substeps = substeps_per_control(empty, self.control_dt)

    @abstractmethod
    def mjcf(self, obstacles: np.ndarray) -> str:
        """The plant with the given obstacle circles [M, 3]."""

    @abstractmethod
    def problems(self, seeds: Sequence[int], ood: bool) -> list[Problem]:
        """One start, goal and obstacle set per seed (the same start and goal in ID and OOD)."""

    def make_env(self, seeds: Sequence[int], ood: bool | None = None) -> MujocoBatchEnv:
        """One plant per seed; ``ood`` defaults to the config's ``ood``."""
        ood = self.ood if ood is None else bool(ood)
        problems = self.problems(seeds, ood)
        if not problems:
            raise ValueError("seeds: expected at least one seed, got none")
        models = [mujoco.MjModel.from_xml_string(self.mjcf(p.obstacles)) for p in problems]
        dtype = torch.get_default_dtype()
        scene = Scene(goal=torch.tensor(np.stack([p.goal for p in problems]), dtype=dtype),
                      obstacles=torch.tensor(np.stack([p.obstacles for p in problems]), dtype=dtype))
        return MujocoBatchEnv(models, np.stack([p.start for p in problems]), scene, self.control_dt)

    def make_planning_model(self, env: Env, backend: str) -> PlanningModel:
        return make_planning_model(self.dynamics(), env, backend, self.state_dim, self.action_dim)

    def check_cost_inputs(self, state: Tensor, states: Tensor, actions: Tensor, scene: Scene) -> None:
        check_rollout_inputs(state, actions, self.state_dim, self.action_dim)
        B, K, T, _ = actions.shape
        check_shape("states", states, B=B, K=K, T=T, nx=self.state_dim)
        check_shape("scene.goal", scene.goal, B=B, xy=2)
        check_shape("scene.obstacles", scene.obstacles, B=B, M=None, xyr=3)

    def check_observation_inputs(self, state: Tensor, goal: Tensor) -> None:
        if state.shape[-1] != self.state_dim or goal.shape[-1] != 2 or state.shape[:-1] != goal.shape[:-1]:
            raise ValueError(f"state, goal: expected [..., {self.state_dim}] and [..., 2] with the same "
                             f"leading shape, got {list(state.shape)} and {list(goal.shape)}")
