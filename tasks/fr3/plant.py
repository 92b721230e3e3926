"""The FR3 plant: B episodes, one MjModel/MjData each, joint-position targets held for a control period.

The model's position actuators are the paper's low-level PD. Contacts are checked after every
physics step; a collision is the arm penetrating the floor or the obstacle (self-contacts are the
robot's own business, and the obstacle's ``gap`` zone only informs the planning cost).
"""
from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from torch_proxpi.tasks.fr3.robot import END_EFFECTOR
from torch_proxpi.tasks.fr3.scene import FLOOR, OBSTACLE, TARGET, robot_geoms

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def substeps_per_control(model: mujoco.MjModel, control_dt: float) -> int:
    """Physics steps per control period; the period must be a whole number of timesteps."""
    n = round(control_dt / model.opt.timestep)
    if n < 1 or abs(n * model.opt.timestep - control_dt) > 1e-9:
        raise ValueError(f"control_dt: expected a positive multiple of the physics timestep "
                         f"{model.opt.timestep}, got {control_dt}")
    return n


class FR3Plant:
    def __init__(self, models: Sequence[mujoco.MjModel], starts: np.ndarray, goal_positions: np.ndarray,
                 goal_quats: np.ndarray, control_dt: float):
        if not len(models) == len(starts) == len(goal_positions) == len(goal_quats):
            raise ValueError(f"models, starts, goal positions and goal quats: expected one per seed, got "
                             f"{len(models)}, {len(starts)}, {len(goal_positions)} and {len(goal_quats)}")
        self.models = list(models)
        self.datas = [mujoco.MjData(m) for m in self.models]
        self.substeps = substeps_per_control(self.models[0], control_dt)
        self.starts = np.asarray(starts, dtype=np.float64)
        self.goal_positions = np.asarray(goal_positions, dtype=np.float64)
        self.goal_quats = np.asarray(goal_quats, dtype=np.float64)
        m0 = self.models[0]
        self.nstate = mujoco.mj_stateSize(m0, STATE_SPEC)
        self._site = m0.site(END_EFFECTOR).id
        self._target = m0.body(TARGET).mocapid[0]
        self._robot = robot_geoms(m0)
        scene_geoms = [m0.geom(FLOOR).id] + ([m0.geom(OBSTACLE).id] if mujoco.mj_name2id(
            m0, mujoco.mjtObj.mjOBJ_GEOM, OBSTACLE) >= 0 else [])
        self._scene = np.isin(np.arange(m0.ngeom), scene_geoms)
        self._ctrl_range = m0.actuator_ctrlrange.copy()
        self.collided = np.zeros(len(self.models), dtype=bool)

    @property
    def batch_size(self) -> int:
        return len(self.models)

    def reset(self) -> None:
        for b, (m, d) in enumerate(zip(self.models, self.datas)):
            mujoco.mj_resetData(m, d)
            d.qpos[:] = self.starts[b]
            d.ctrl[:] = self.starts[b]  # hold the start posture
            d.mocap_pos[self._target] = self.goal_positions[b]
            d.mocap_quat[self._target] = self.goal_quats[b]
            mujoco.mj_forward(m, d)
        self.collided[:] = [self._touches_scene(d) for d in self.datas]

    def step(self, targets: np.ndarray) -> None:
        """Hold joint-position targets [B, 7] (clipped to the actuators' ranges) for one control period."""
        targets = np.clip(targets, self._ctrl_range[:, 0], self._ctrl_range[:, 1])
        for b, (m, d) in enumerate(zip(self.models, self.datas)):
            d.ctrl[:] = targets[b]
            for _ in range(self.substeps):
                mujoco.mj_step(m, d)  # its contacts are those of the configuration it started from
                self.collided[b] |= self._touches_scene(d)
            mujoco.mj_forward(m, d)  # positions and contacts of the configuration reached
            self.collided[b] |= self._touches_scene(d)

    def physics_state(self) -> np.ndarray:
        """[B, nstate] the full physics state (time, qpos, qvel, act, ...)."""
        out = np.zeros((self.batch_size, self.nstate))
        for b, (m, d) in enumerate(zip(self.models, self.datas)):
            mujoco.mj_getState(m, d, out[b], STATE_SPEC)
        return out

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q [B, 7], dq [B, 7])."""
        return np.stack([d.qpos.copy() for d in self.datas]), np.stack([d.qvel.copy() for d in self.datas])

    def end_effector(self) -> tuple[np.ndarray, np.ndarray]:
        """(position [B, 3], quat (w, x, y, z) [B, 4]) of the end-effector site."""
        quats = np.zeros((self.batch_size, 4))
        for b, d in enumerate(self.datas):
            mujoco.mju_mat2Quat(quats[b], d.site_xmat[self._site])
        return np.stack([d.site_xpos[self._site].copy() for d in self.datas]), quats

    def _touches_scene(self, d: mujoco.MjData) -> bool:
        if d.ncon == 0:
            return False
        c = d.contact[: d.ncon]
        g1, g2 = c.geom[:, 0], c.geom[:, 1]
        hit = (self._robot[g1] & self._scene[g2]) | (self._robot[g2] & self._scene[g1])
        return bool((hit & (c.dist < 0)).any())
