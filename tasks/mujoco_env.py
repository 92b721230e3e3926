"""The MuJoCo plant shared by the low-DoF tasks: B seeds, one MjModel/MjData pair each."""
from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.tasks.base import Env, Scene
from torch_proxpi.tasks.shapes import check_shape

TRACKED_SITE = "tracked"  # the point whose planar position is compared with the goal
OBSTACLE_PREFIX = "obstacle"  # geoms named so are obstacles; geoms on non-world bodies are the robot


def substeps_per_control(model: mujoco.MjModel, control_dt: float) -> int:
    """Physics steps per control period; the period must be a whole number of timesteps."""
    n = round(control_dt / model.opt.timestep)
    if n < 1 or abs(n * model.opt.timestep - control_dt) > 1e-9:
        raise ValueError(f"control_dt: expected a positive multiple of the physics timestep "
                         f"{model.opt.timestep}, got {control_dt}")
    return n


class MujocoBatchEnv(Env):
    """Holds each control for the physics sub-steps and checks contacts after every one of them.

    The models differ only in where the OOD obstacle sits, so they share one size signature and
    ``mujoco.rollout`` can take them as a batch. States are (qpos, qvel).
    """

    def __init__(self, models: Sequence[mujoco.MjModel], initial_qpos: np.ndarray, scene: Scene,
                 control_dt: float):
        if len(models) != initial_qpos.shape[0] or len(models) != scene.goal.shape[0]:
            raise ValueError(f"models, initial_qpos and scene.goal: expected one per seed, got "
                             f"{len(models)}, {initial_qpos.shape[0]} and {scene.goal.shape[0]}")
        self.models = list(models)
        self.datas = [mujoco.MjData(m) for m in self.models]
        self.scene = scene
        self.substeps = substeps_per_control(self.models[0], control_dt)
        self._initial_qpos = np.asarray(initial_qpos, dtype=np.float64)
        self._goal = scene.goal.detach().cpu().double().numpy()
        m0 = self.models[0]
        self._site = mujoco.mj_name2id(m0, mujoco.mjtObj.mjOBJ_SITE, TRACKED_SITE)
        if self._site < 0:
            raise ValueError(f"model: expected a site named {TRACKED_SITE!r}, found none")
        names = [mujoco.mj_id2name(m0, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m0.ngeom)]
        self._is_obstacle = np.array([n.startswith(OBSTACLE_PREFIX) for n in names])
        self._is_robot = m0.geom_bodyid != 0
        self._collided = np.zeros(len(self.models), dtype=bool)
        self._states: list[np.ndarray] = []
        self._positions: list[np.ndarray] = []

    @property
    def batch_size(self) -> int:
        return len(self.models)

    @property
    def action_dim(self) -> int:
        return self.models[0].nu

    def reset(self) -> Tensor:
        for m, d, q in zip(self.models, self.datas, self._initial_qpos):
            mujoco.mj_resetData(m, d)
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
        self._collided[:] = False
        self._check_contacts()
        self._states = [self._read_states()]
        self._positions = [self._read_positions()]
        return self.state()

    def step(self, action: Tensor) -> Tensor:
        if not self._states:
            raise ValueError("step: expected reset() before the first step, got none")
        check_shape("action", action, B=self.batch_size, nu=self.action_dim)
        controls = action.detach().cpu().double().numpy()
        for b, (m, d) in enumerate(zip(self.models, self.datas)):
            d.ctrl[:] = controls[b]
            for _ in range(self.substeps):
                mujoco.mj_step(m, d)  # its contacts are those of the configuration it started from
                self._collided[b] |= self._touches_obstacle(d)
            mujoco.mj_forward(m, d)  # positions and contacts of the configuration reached
            self._collided[b] |= self._touches_obstacle(d)
        self._states.append(self._read_states())
        self._positions.append(self._read_positions())
        return self.state()

    def state(self) -> Tensor:
        return self._to_torch(self._states[-1])

    def collided(self) -> Tensor:
        return torch.from_numpy(self._collided.copy())

    def position_error(self) -> Tensor:
        return self._to_torch(np.linalg.norm(self._positions[-1] - self._goal, axis=-1))

    def initial_error(self) -> Tensor:
        """[B] e_p^0, the distance to the goal at reset."""
        return self._to_torch(np.linalg.norm(self._positions[0] - self._goal, axis=-1))

    def error_history(self) -> Tensor:
        """[B, N] e_p after each of the N steps taken since reset (the input of ``progress``)."""
        return self._to_torch(np.linalg.norm(np.stack(self._positions[1:], 1) - self._goal[:, None], axis=-1))

    def position_history(self) -> Tensor:
        """[B, N + 1, 2] executed planar path of the tracked point (base centre or end effector)."""
        return self._to_torch(np.stack(self._positions, axis=1))

    def state_history(self) -> Tensor:
        """[B, N + 1, nx] executed states, from reset on."""
        return self._to_torch(np.stack(self._states, axis=1))

    def _check_contacts(self) -> None:
        for b, d in enumerate(self.datas):
            self._collided[b] |= self._touches_obstacle(d)

    def _touches_obstacle(self, d: mujoco.MjData) -> bool:
        if d.ncon == 0:
            return False
        g = d.contact.geom[: d.ncon]
        hit = (self._is_obstacle[g[:, 0]] & self._is_robot[g[:, 1]]) | (self._is_obstacle[g[:, 1]] & self._is_robot[g[:, 0]])
        return bool(hit.any())

    def _read_states(self) -> np.ndarray:
        return np.stack([np.concatenate((d.qpos, d.qvel)) for d in self.datas])

    def _read_positions(self) -> np.ndarray:
        return np.stack([d.site_xpos[self._site, :2].copy() for d in self.datas])

    @staticmethod
    def _to_torch(a: np.ndarray) -> Tensor:
        return torch.from_numpy(a).to(torch.get_default_dtype())
