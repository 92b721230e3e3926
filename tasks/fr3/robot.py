"""The Menagerie FR3 as this task uses it: joint names, limits, home posture and the end-effector site."""
from __future__ import annotations

import mujoco
import numpy as np

from torch_proxpi.menagerie import menagerie_spec

MENAGERIE_NAME = "franka_fr3"
JOINTS = tuple(f"fr3_joint{i}" for i in range(1, 8))
LINKS = tuple(f"fr3_link{i}" for i in range(1, 8))  # the moving links; fr3_link0 is fixed to the floor
END_EFFECTOR = "end_effector"
# The flange (Menagerie's attachment_site): the FR3 model carries no hand.
END_EFFECTOR_OFFSET = (0.0, 0.0, 0.107)
HOME = np.array([0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853])  # Menagerie's "home" keyframe
SHOULDER = np.array([0.0, 0.0, 0.333])  # joint 2's axis passes here, fixed whatever joint 1 does
# [m] bound on the flange's distance from the shoulder: |(0.0825, 0.316)| + |(0.0825, 0.384)| + |(0.088, 0.107)|
# (200k random configurations within the joint limits reach at most 0.858)
REACH = 0.86


def fr3_spec(entry: str = "fr3") -> mujoco.MjSpec:
    """Menagerie's FR3 ("fr3": the arm alone; "scene": with floor and light) plus the end-effector site."""
    spec = menagerie_spec(MENAGERIE_NAME, entry)
    spec.body(LINKS[-1]).add_site(name=END_EFFECTOR, pos=list(END_EFFECTOR_OFFSET), size=[0.005, 0, 0],
                                  rgba=[1, 1, 1, 0.5], group=4)
    return spec


def joint_limits(model: mujoco.MjModel) -> np.ndarray:
    """[7, 2] (low, high) of the arm joints, in the order of :data:`JOINTS`."""
    return np.stack([model.joint(name).range for name in JOINTS])
