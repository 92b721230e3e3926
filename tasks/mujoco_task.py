"""The generic MuJoCo platform: a Menagerie robot composed with scene elements through ``mujoco.MjSpec``.

A platform subclasses :class:`MujocoTask` and says how to build one seed's model (robot, floor or
table, obstacle in place, target marker), its start and its scene; this class compiles the plant and
a (possibly coarser) planning model per seed, steps the plant with the full physics state as the task
state, and plans with ``mujoco.rollout`` whose predictions are the full physics state followed by the
model's sensor readings (an end-effector frame, a distance to the obstacle) at each control step.
"""
from __future__ import annotations

from abc import abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from torch import Tensor

from torch_proxpi.contract.planning import check_backend, check_rollout_inputs
from torch_proxpi.contract.task import Env, PlanningModel, Scene, Task
from torch_proxpi.tasks.mujoco_env import MujocoBatchEnv, episode_problems, substeps_per_control
from torch_proxpi.tasks.mujoco_rollout import MujocoPlanningModel
from torch_proxpi.tasks.mujoco_state import FullPhysicsState
from torch_proxpi.tasks.mujoco_warp import WarpPlanningModel
from torch_proxpi.validation import check_shape

CONES = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}


@dataclass(frozen=True)
class MujocoProblem:
    """One seed's episode: what its model holds (``model_key`` names it for caching), where it starts."""

    model_key: Any  # equal keys build equal models (e.g. the obstacle's pose; None without one)
    qpos: np.ndarray  # [nq] initial configuration
    ctrl: np.ndarray  # [nu] initial controls (a position servo's hold target)


@dataclass(frozen=True)
class PhysicsSettings:
    """MjOption overrides of one model (the plant, or the coarser planning model)."""

    timestep: float
    iterations: int | None = None  # solver iterations
    ls_iterations: int | None = None  # line-search iterations
    cone: str | None = None  # friction cone, "pyramidal" or "elliptic" (None: the model's)
    impratio: float | None = None  # frictional-to-normal constraint impedance ratio (None: the model's)

    def __post_init__(self):
        if self.cone is not None:
            check_cone(self.cone)
        if self.impratio is not None and not self.impratio >= 1:
            raise ValueError(f"impratio: expected a ratio >= 1 or None, got {self.impratio}")

    def apply(self, spec: mujoco.MjSpec) -> mujoco.MjSpec:
        """Set these options on ``spec`` (those left None keep the model's); returns it."""
        spec.option.timestep = self.timestep
        if self.iterations is not None:
            spec.option.iterations = self.iterations
        if self.ls_iterations is not None:
            spec.option.ls_iterations = self.ls_iterations
        if self.cone is not None:
            spec.option.cone = CONES[self.cone]
        if self.impratio is not None:
            spec.option.impratio = self.impratio
        return spec


def check_cone(cone: str) -> None:
    if cone not in CONES:
        raise ValueError(f"cone: expected one of {sorted(CONES)}, got {cone!r}")


class PhysicsSlices:
    """Slices of MuJoCo's full physics state vector: (time, qpos, qvel, act, ...)."""

    def __init__(self, model: mujoco.MjModel):
        self.nq, self.nv = model.nq, model.nv
        self.size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)

    def qpos(self, state: Tensor) -> Tensor:
        return state[..., 1:1 + self.nq]

    def qvel(self, state: Tensor) -> Tensor:
        return state[..., 1 + self.nq:1 + self.nq + self.nv]


class MujocoTask(Task):
    """A platform on MuJoCo with full-physics planning: ``mujoco.rollout`` in C threads (``mujoco``, the
    default) or MuJoCo Warp on the controller's device (``warp``, the warp extra; float32).

    plant / planning: the physics of the stepped plant and of the planning model. Both must tile
    ``control_dt`` with whole timesteps; the planning model may use fewer, longer ones.
    """

    backends = ("mujoco", "warp")

    def __init__(self, control_dt: float, episode_steps: int, ood: bool, plant: Mapping[str, Any],
                 planning: Mapping[str, Any], controller_defaults: Mapping[str, Any] | None):
        self.control_dt = float(control_dt)
        self.episode_steps = int(episode_steps)
        if self.episode_steps < 1:
            raise ValueError(f"episode_steps: expected >= 1, got {episode_steps}")
        self.ood = bool(ood)
        self.plant = PhysicsSettings(**plant)
        self.planning = PhysicsSettings(**planning)
        self.controller_defaults = dict(controller_defaults or {})
        self._models: dict[tuple[Any, PhysicsSettings], mujoco.MjModel] = {}
        probe = self.compile(self.problems([0], ood=False)[0], self.plant)
        self.layout = PhysicsSlices(probe)
        substeps_per_control(probe, self.control_dt)
        substeps_per_control(self.compile(self.problems([0], ood=False)[0], self.planning), self.control_dt)

    # ------------------------------------------------------------------ what a platform defines
    @abstractmethod
    def build_spec(self, problem: MujocoProblem) -> mujoco.MjSpec:
        """The model of one seed: robot, scene elements, obstacle in place, sensors the cost reads."""

    @abstractmethod
    def problems(self, seeds: Sequence[int], ood: bool) -> list[MujocoProblem]:
        """One problem per seed (the same start and command in ID and OOD)."""

    @abstractmethod
    def make_scene(self, problems: Sequence[MujocoProblem]) -> Scene:
        """The batched scene (command and geometry) of these problems."""

    @abstractmethod
    def measure(self, model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """The signals of one plant now, recorded into the trace for :meth:`progress`."""

    # ------------------------------------------------------------------ built here
    def compile(self, problem: MujocoProblem, physics: PhysicsSettings) -> mujoco.MjModel:
        """The model of ``problem`` with ``physics``; equal model keys share one compiled model."""
        key = (problem.model_key, physics)
        if key not in self._models:
            self._models[key] = physics.apply(self.build_spec(problem)).compile()
        return self._models[key]

    def make_env(self, seeds: Sequence[int], ood: bool | None = None) -> MujocoBatchEnv:
        problems = episode_problems(self, seeds, ood)
        models = [self.compile(p, self.plant) for p in problems]
        return MujocoBatchEnv(models, np.stack([p.qpos for p in problems]), self.make_scene(problems),
                              self.control_dt, FullPhysicsState(models[0]), self.measure,
                              initial_ctrl=np.stack([p.ctrl for p in problems]), problems=problems)

    def planning_problems(self, env: Env) -> Sequence[MujocoProblem]:
        """The problems whose models plan for ``env``'s plants: those this task built them from."""
        return env.problems

    def make_planning_model(self, env: Env, backend: str, threads: int = 1) -> PlanningModel:
        """Planning models of ``env``'s problems (:meth:`planning_problems`), one per plant."""
        check_backend(self.name, backend, self.backends)
        models = [self.compile(p, self.planning) for p in self.planning_problems(env)]
        substeps = substeps_per_control(models[0], self.control_dt)
        if backend == "warp":
            return WarpPlanningModel(models, substeps, sensors=True)
        return MujocoPlanningModel(models, substeps, FullPhysicsState(models[0]), threads, sensors=True)

    def check_cost_inputs(self, state: Tensor, predicted: Tensor, actions: Tensor, scene: Scene) -> None:
        """What a cost of this platform reads: state [B, nstate], predictions [B, K, T, n], actions
        [B, K, T, nu] and a scene of B problems."""
        check_rollout_inputs(state, actions, self.layout.size, self.action_dim)
        B, K, T, _ = actions.shape
        check_shape("predicted", predicted, B=B, K=K, T=T, n=None)
        scene.check_batch(B)

    def split_prediction(self, predicted: Tensor) -> tuple[Tensor, Tensor]:
        """predictions [..., n] -> (full physics states [..., nstate], sensor readings [..., nsensordata])."""
        return predicted[..., :self.layout.size], predicted[..., self.layout.size:]

    @staticmethod
    def model_files(directory: Path) -> tuple[Path, ...]:
        """Every file of a model folder (XML, meshes), for the results' provenance."""
        return tuple(sorted(p for p in directory.rglob("*") if p.is_file() and p.suffix.lower() in
                            {".xml", ".stl", ".obj", ".msh", ".png"}))
