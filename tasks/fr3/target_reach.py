"""The single-target FR3 reach: the scenario the ACT prior is trained on (paper App. "Experimental Details")
and the target switch starts from (tasks/fr3/switch.py).

The robot is Menagerie's FR3 scene (arm on a floor, no hand); its seven position actuators track joint
targets, the control that the prior predicts. The end effector is Menagerie's ``attachment_site``, the
flange. The target pose is (0.5, 0, 0.336) m with the usual top-down grasp orientation: the flange z-axis
pointing straight down and its x-axis at 45 degrees between world +x and +y, which is the flange
orientation of Menagerie's ``home`` keyframe (a Franka Hand mounted on it, turned -45 degrees about the
flange axis, has quaternion (0, 1, 0, 0): fingers closing along world y).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from torch_proxpi.menagerie import menagerie_spec

ROBOT, ENTRY = "franka_fr3", "scene"
EE_SITE = "attachment_site"
HOME_KEY = "home"
TARGET_POS = np.array([0.5, 0.0, 0.336])
TARGET_QUAT = np.array([0.0, math.cos(math.pi / 8), math.sin(math.pi / 8), 0.0])  # (w, x, y, z)
# The commanded target of the switch experiment, which the prior never sees.
SWITCH_TARGET_POS = np.array([0.4, 0.35, 0.336])
CONTROL_DT = 0.02  # s, 50 Hz: ten 2 ms physics steps per control period
NUM_JOINTS = 7

# Random starts: home plus a uniform offset per joint, kept away from the joint limits, with the flange
# above the floor and no contact (self or floor).
START_SPREAD = np.array([0.6, 0.4, 0.6, 0.4, 0.6, 0.4, 0.6])  # rad
LIMIT_MARGIN = 0.1  # rad
MIN_START_HEIGHT = 0.2  # m, flange above the floor


def load_model() -> mujoco.MjModel:
    model = menagerie_spec(ROBOT, ENTRY).compile()
    if model.nq != NUM_JOINTS or model.nv != NUM_JOINTS or model.nu != NUM_JOINTS:
        raise ValueError(f"{ROBOT}/{ENTRY}: expected nq = nv = nu = {NUM_JOINTS}, got "
                         f"nq={model.nq}, nv={model.nv}, nu={model.nu}")
    return model


def substeps(model: mujoco.MjModel) -> int:
    n = round(CONTROL_DT / model.opt.timestep)
    if n < 1 or abs(n * model.opt.timestep - CONTROL_DT) > 1e-9:
        raise ValueError(f"control period {CONTROL_DT} s is not a multiple of the timestep {model.opt.timestep} s")
    return n


def site_id(model: mujoco.MjModel) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, EE_SITE)


def home_qpos(model: mujoco.MjModel) -> np.ndarray:
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEY)
    return model.key_qpos[key].copy()


def sample_start(model: mujoco.MjModel, seed: int, data: mujoco.MjData | None = None) -> np.ndarray:
    """A collision-free random start configuration q0 [7] for ``seed`` (the same seed, the same start)."""
    data = data if data is not None else mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    low, high = model.jnt_range[:, 0] + LIMIT_MARGIN, model.jnt_range[:, 1] - LIMIT_MARGIN
    home, site = home_qpos(model), site_id(model)
    for _ in range(1000):
        q = np.clip(home + rng.uniform(-START_SPREAD, START_SPREAD), low, high)
        data.qpos[:] = q
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        if data.ncon == 0 and data.site_xpos[site, 2] > MIN_START_HEIGHT:
            return q
    raise RuntimeError(f"seed {seed}: no collision-free start found in 1000 draws")


def site_pose(data: mujoco.MjData, site: int) -> tuple[np.ndarray, np.ndarray]:
    """(position [3], quaternion (w, x, y, z) [4]) of a site."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, data.site_xmat[site])
    return data.site_xpos[site].copy(), quat


def orientation_error(quat: np.ndarray, target_quat: np.ndarray) -> np.ndarray:
    """World-frame rotation vector [3] that turns ``quat`` into ``target_quat``."""
    inverse, error, rotvec = np.empty(4), np.empty(4), np.empty(3)
    mujoco.mju_negQuat(inverse, quat)
    mujoco.mju_mulQuat(error, target_quat, inverse)
    mujoco.mju_quat2Vel(rotvec, error, 1.0)
    return rotvec


def pose_error(data: mujoco.MjData, site: int, target_pos: np.ndarray = TARGET_POS,
               target_quat: np.ndarray = TARGET_QUAT) -> tuple[float, float]:
    """(position error in m, orientation error in rad) of the flange from a target pose."""
    pos, quat = site_pose(data, site)
    return float(np.linalg.norm(target_pos - pos)), float(np.linalg.norm(orientation_error(quat, target_quat)))
