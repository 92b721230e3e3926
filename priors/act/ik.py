"""Damped least-squares IK on MuJoCo's site Jacobian (``mj_jacSite``), and the demonstrator built on it.

The demonstrator is resolved-rate control in joint space: at every control step it turns the flange's
pose error, measured on the simulated robot, into a bounded twist, maps it to joint velocities through
the damped pseudo-inverse (with a null-space pull toward a rest posture, which settles the FR3's
redundant seventh degree of freedom), and integrates them into the joint-position targets that the
position actuators track. Integrating the targets against the measured error removes the steady-state
sag that the position servos have under gravity.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from torch_proxpi.tasks.fr3.target_reach import orientation_error, site_pose

# FR3 joint velocity limits (rad/s, Franka's published FR3 limits); the demonstrations use half of them.
FR3_MAX_JOINT_VELOCITY = np.array([2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26])


def site_jacobian(model: mujoco.MjModel, data: mujoco.MjData, site: int) -> np.ndarray:
    """[6, nv]: linear rows then angular rows, world frame, at the configuration in ``data``."""
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site)
    return np.vstack((jacp, jacr))


def pose_error_vector(data: mujoco.MjData, site: int, target_pos: np.ndarray, target_quat: np.ndarray) -> np.ndarray:
    """[6]: position error then world-frame rotation-vector error of a site."""
    pos, quat = site_pose(data, site)
    return np.concatenate((target_pos - pos, orientation_error(quat, target_quat)))


def damped_pseudo_inverse(jac: np.ndarray, damping: float) -> np.ndarray:
    """J^T (J J^T + damping^2 I)^-1, [nv, 6]."""
    gram = jac @ jac.T + damping**2 * np.eye(jac.shape[0])
    return np.linalg.solve(gram, jac).T


def solve_ik(model: mujoco.MjModel, q_init: np.ndarray, site: int, target_pos: np.ndarray, target_quat: np.ndarray,
             damping: float = 1e-3, iterations: int = 200, tolerance: float = 1e-6) -> np.ndarray:
    """Joint positions [nq] putting ``site`` at the target pose (kinematics only), from ``q_init``."""
    data = mujoco.MjData(model)
    low, high = model.jnt_range[:, 0], model.jnt_range[:, 1]
    q = np.asarray(q_init, dtype=np.float64).copy()
    for _ in range(iterations):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        error = pose_error_vector(data, site, target_pos, target_quat)
        if np.linalg.norm(error) < tolerance:
            return q
        q = np.clip(q + damped_pseudo_inverse(site_jacobian(model, data, site), damping) @ error, low, high)
    raise RuntimeError(f"IK did not reach the target pose {target_pos}, {target_quat} within {iterations} "
                       f"iterations (error {np.linalg.norm(error):.2e})")


@dataclass(frozen=True)
class ResolvedRateGains:
    position_gain: float = 2.0  # 1/s
    orientation_gain: float = 2.0  # 1/s
    max_speed: float = 0.3  # m/s, flange
    max_angular_speed: float = 1.0  # rad/s
    null_space_gain: float = 1.0  # 1/s, toward the rest posture
    damping: float = 0.05
    joint_velocity_fraction: float = 0.5  # of the FR3 limits


def _clip_norm(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = np.linalg.norm(vector)
    return vector if norm <= limit else vector * (limit / norm)


class ResolvedRateDemonstrator:
    """Joint-position targets that drive the flange to one fixed pose; call once per control period."""

    def __init__(self, model: mujoco.MjModel, site: int, target_pos: np.ndarray, target_quat: np.ndarray,
                 rest_qpos: np.ndarray, control_dt: float, gains: ResolvedRateGains = ResolvedRateGains()):
        self.model, self.site, self.control_dt, self.gains = model, site, control_dt, gains
        self.target_pos, self.target_quat = np.asarray(target_pos), np.asarray(target_quat)
        self.rest_qpos = np.asarray(rest_qpos)
        self._max_joint_velocity = gains.joint_velocity_fraction * FR3_MAX_JOINT_VELOCITY
        self._targets: np.ndarray | None = None

    def reset(self, qpos: np.ndarray) -> None:
        """Start the targets at the robot's configuration."""
        self._targets = np.asarray(qpos, dtype=np.float64).copy()

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        """Next joint targets [nu] from the measured state in ``data`` (positions and Jacobians current)."""
        if self._targets is None:
            raise ValueError("ResolvedRateDemonstrator: expected reset(qpos) before the first call")
        g = self.gains
        error = pose_error_vector(data, self.site, self.target_pos, self.target_quat)
        twist = np.concatenate((_clip_norm(g.position_gain * error[:3], g.max_speed),
                                _clip_norm(g.orientation_gain * error[3:], g.max_angular_speed)))
        jac = site_jacobian(self.model, data, self.site)
        pinv = damped_pseudo_inverse(jac, g.damping)
        null_space = np.eye(self.model.nv) - pinv @ jac
        velocity = pinv @ twist + null_space @ (g.null_space_gain * (self.rest_qpos - data.qpos))
        velocity = np.clip(velocity, -self._max_joint_velocity, self._max_joint_velocity)
        low, high = self.model.jnt_range[:, 0], self.model.jnt_range[:, 1]
        self._targets = np.clip(self._targets + self.control_dt * velocity, low, high)
        return self._targets.copy()
