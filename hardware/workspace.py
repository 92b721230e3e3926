"""Where a commanded joint target may put the arm: inside the joint limits, and the flange inside a
Cartesian box of the base frame (a lab sets it to its table and walls)."""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from torch_proxpi.hardware.limits import JointLimits

FLANGE_SITE = "attachment_site"  # Menagerie fr3.xml: the flange, 0.107 m past joint 7
# A float32 action at a joint limit rounds up to 1e-7 rad past it: accepted (the filter clips).
_LIMIT_ROUNDING = 1e-6  # rad


class FR3Kinematics:
    """Forward kinematics of Menagerie's FR3 arm (no scene) at one site."""

    def __init__(self, site: str = FLANGE_SITE):
        from torch_proxpi.menagerie import menagerie_spec

        self.model = menagerie_spec("franka_fr3", "fr3").compile()
        self.data = mujoco.MjData(self.model)
        self.site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, site)
        if self.site < 0:
            raise ValueError(f"site: expected a site of Menagerie's fr3.xml such as {FLANGE_SITE!r}, got {site!r}")

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Site position [3] m and orientation quaternion [4] (w, x, y, z) at joint positions ``q``."""
        self.data.qpos[:7] = q
        mujoco.mj_kinematics(self.model, self.data)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.data.site_xmat[self.site])
        return self.data.site_xpos[self.site].copy(), quat


@dataclass(frozen=True)
class Workspace:
    """``low`` / ``high``: corners [m] of the box the flange must stay in (base frame)."""

    low: tuple[float, float, float] = (-0.85, -0.85, 0.05)
    high: tuple[float, float, float] = (0.85, 0.85, 1.25)

    def __post_init__(self):
        low, high = np.asarray(self.low, float), np.asarray(self.high, float)
        if low.shape != (3,) or high.shape != (3,) or not np.all(np.isfinite(low + high)) or np.any(low >= high):
            raise ValueError(f"workspace: expected finite corners low < high of 3 numbers each, got {self.low!r}, {self.high!r}")

    def violation(self, q: np.ndarray, limits: JointLimits, kinematics: FR3Kinematics) -> str | None:
        """Why the joint target ``q`` [7] may not be commanded, or None when it may."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (7,):
            return f"joint target: expected 7 joint positions, got shape {q.shape}"
        bad = np.flatnonzero(~np.isfinite(q))
        if bad.size:
            return f"joint target: joint {bad[0] + 1} is {q[bad[0]]}, expected a finite number"
        out = np.flatnonzero((q < limits.q_min - _LIMIT_ROUNDING) | (q > limits.q_max + _LIMIT_ROUNDING))
        if out.size:
            i = out[0]
            return (f"joint target: joint {i + 1} = {q[i]:.6g} rad, outside the FR3 limits "
                    f"[{limits.q_min[i]}, {limits.q_max[i]}]")
        pos, _ = kinematics.pose(q)
        if np.any(pos < self.low) or np.any(pos > self.high):
            return (f"joint target puts the flange at {np.round(pos, 3).tolist()} m, outside the workspace "
                    f"box {list(self.low)} .. {list(self.high)}")
        return None
