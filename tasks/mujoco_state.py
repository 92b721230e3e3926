"""How a MuJoCo plant's physics state becomes the task's state vector, and back.

``FullPhysicsState`` is MuJoCo's own full physics state (``mjSTATE_FULLPHYSICS``: time, qpos, qvel,
actuator activations, history, plugin state), so rollouts start exactly where the plant is; the
generic Menagerie tasks use it. ``PositionVelocityState`` is (qpos, qvel), the layout of the low-DoF
torch twins; it is offered only for models whose full physics state holds nothing else.
"""
from __future__ import annotations

from typing import Protocol

import mujoco
import numpy as np

FULL_PHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS


def full_physics_size(model: mujoco.MjModel) -> int:
    return mujoco.mj_stateSize(model, FULL_PHYSICS)


class StateLayout(Protocol):
    """Which state vector a task reads of its plant, converted to and from MuJoCo's full physics state
    (FullPhysicsState, PositionVelocityState); tasks/mujoco_task.py's PhysicsSlices reads pieces of it."""

    size: int

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """The task state [size] of ``data`` now."""

    def to_physics(self, states: np.ndarray) -> np.ndarray:
        """[N, size] task states -> [N, nphysics] full physics states, for ``mujoco.rollout``."""

    def from_physics(self, physics: np.ndarray) -> np.ndarray:
        """[..., nphysics] full physics states -> [..., size] task states."""


class FullPhysicsState:
    """The task state is the full physics state itself."""

    def __init__(self, model: mujoco.MjModel):
        self.size = full_physics_size(model)

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        state = np.empty(self.size)
        mujoco.mj_getState(model, data, state, FULL_PHYSICS)
        return state

    def to_physics(self, states: np.ndarray) -> np.ndarray:
        return states

    def from_physics(self, physics: np.ndarray) -> np.ndarray:
        return physics


class PositionVelocityState:
    """The task state is (qpos, qvel); full physics adds only the time entry in front."""

    def __init__(self, model: mujoco.MjModel):
        self.nq, self.nv = model.nq, model.nv
        self.size = self.nq + self.nv
        self._time = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME)
        extra = full_physics_size(model) - self._time - self.size
        if extra:
            raise ValueError(f"model: its full physics state holds {extra} entries beyond (time, qpos, qvel) "
                             f"(activations, history or plugin state); use FullPhysicsState")

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        return np.concatenate((data.qpos, data.qvel))

    def to_physics(self, states: np.ndarray) -> np.ndarray:
        return np.concatenate((np.zeros((states.shape[0], self._time)), states), axis=1)

    def from_physics(self, physics: np.ndarray) -> np.ndarray:
        return physics[..., self._time:]
