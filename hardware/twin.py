"""The MuJoCo twin: Menagerie's FR3 run as if it were the robot.

One physics step of 1 ms per command (the FR3's control cycle), the model's position actuators
standing in for the robot's joint-level PD, and what a real robot adds on top: real-time pacing
(optional), Gaussian noise on the measured joints and a measurement latency of whole cycles.
"""
from __future__ import annotations

from collections import deque

import mujoco
import numpy as np

from torch_proxpi.hardware.backend import FR3_HOME, ConnectionFailed, RobotState
from torch_proxpi.hardware.limits import SERVO_DT
from torch_proxpi.hardware.safety import SafeTarget, require_safe


def fr3_scene_model(timestep: float = SERVO_DT) -> mujoco.MjModel:
    """Menagerie's FR3 scene (arm and floor) with the physics step set to ``timestep``."""
    from torch_proxpi.menagerie import menagerie_spec

    model = menagerie_spec("franka_fr3", "scene").compile()
    model.opt.timestep = timestep
    return model


class MujocoTwinBackend:
    """``realtime``: pace the servo loop on wall time (otherwise the robot waits for the planner);
    ``noise_q`` / ``noise_dq``: std of the measurement noise [rad, rad/s]; ``latency``: measurement
    delay [s], rounded to whole cycles; ``seed`` seeds the noise."""

    name = "mujoco_twin"
    period = SERVO_DT

    def __init__(self, initial_q=FR3_HOME, realtime: bool = False, noise_q: float = 0.0,
                 noise_dq: float = 0.0, latency: float = 0.0, seed: int = 0):
        for label, value in (("noise_q", noise_q), ("noise_dq", noise_dq), ("latency", latency)):
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{label}: expected a finite number >= 0, got {value!r}")
        self.initial_q = np.array(initial_q, dtype=np.float64)
        if self.initial_q.shape != (7,):
            raise ValueError(f"initial_q: expected 7 joint positions, got {initial_q!r}")
        self.realtime = realtime
        self.noise_q, self.noise_dq = float(noise_q), float(noise_dq)
        self.latency_ticks = int(round(latency / self.period))
        self.seed = seed
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None

    def connect(self) -> None:
        try:
            self.model = fr3_scene_model(self.period)
        except (ImportError, FileNotFoundError, ValueError) as error:
            raise ConnectionFailed(f"MuJoCo twin: cannot load Menagerie's franka_fr3 scene: {error}") from error
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:7] = self.initial_q
        self.data.ctrl[:7] = self.initial_q
        mujoco.mj_forward(self.model, self.data)
        robot_bodies = np.arange(self.model.nbody) != 0
        self._robot_geom = robot_bodies[self.model.geom_bodyid]
        self._rng = np.random.default_rng(self.seed)
        self._seq = 0
        self._true = deque([self._true_state()], maxlen=self.latency_ticks + 1)

    def read_state(self) -> RobotState:
        oldest = self._true[0]  # latency_ticks cycles old once the buffer is full
        q = oldest.q + self._rng.normal(0.0, self.noise_q, 7) if self.noise_q else oldest.q
        dq = oldest.dq + self._rng.normal(0.0, self.noise_dq, 7) if self.noise_dq else oldest.dq
        return RobotState(oldest.time, q, dq, oldest.seq, None, oldest.collision)

    def command(self, target: SafeTarget) -> None:
        target = require_safe(target)
        self.data.ctrl[:7] = target.q
        mujoco.mj_step(self.model, self.data)
        self._seq += 1
        self._true.append(self._true_state())

    def recover(self) -> bool:
        return True  # the twin raises no reflexes

    def stop(self) -> None:
        """The position actuators keep holding the last target, like the FR3's brakes."""

    def _true_state(self) -> RobotState:
        d = self.data
        return RobotState(float(d.time), d.qpos[:7].copy(), d.qvel[:7].copy(), self._seq, None,
                          self._touches_surroundings())

    def _touches_surroundings(self) -> bool:
        n = self.data.ncon
        if n == 0:
            return False
        geoms = self.data.contact.geom[:n]
        robot = self._robot_geom[geoms]
        return bool(np.any(robot[:, 0] != robot[:, 1]))
