"""What the Unitree Go2 and G1 are: their Menagerie entries, joint names and the PD they were trained with.

The gains are those of the Unitree RL Lab velocity policies (their deploy.yaml); a unit test checks
them against the files, so the plant needs no policy file to be built.
"""
from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True)
class JointGains:
    """Position PD gains of the joints whose names match ``pattern`` (a full-match regular expression)."""

    pattern: str
    kp: float
    kd: float


@dataclass(frozen=True)
class UnitreeRobot:
    """One robot: its Menagerie model, how it differs from training, and its standing pose.

    sdk_joints:        joint names in Unitree SDK motor order, the order deploy.yaml's joint_ids_map,
                       stiffness and damping index.
    gains:             position PD per joint; the first pattern that matches a joint applies.
    joint_damping:     passive joint damping (None: Menagerie's), frictionloss likewise.
    foot_geoms:        names of the foot collision geoms; foot_condim, when set, replaces their condim.
    standing_joints:   (pattern, angle) of the standing pose, first match applies, unmatched joints 0;
                       the policies' default_joint_pos.
    standing_height:   base (free joint) height of the standing pose.
    policy_folder:     folder of the Unitree RL Lab velocity policy (ONNX + deploy.yaml) of this robot.
    """

    name: str
    menagerie_name: str
    base_body: str
    sdk_joints: tuple[str, ...]
    gains: tuple[JointGains, ...]
    standing_joints: tuple[tuple[str, float], ...]
    standing_height: float
    policy_folder: str
    joint_damping: float | None = None
    joint_frictionloss: float | None = None
    foot_geoms: tuple[str, ...] = ()
    foot_condim: int | None = None

    def joint_gains(self, joint: str) -> tuple[float, float]:
        """(kp, kd) of ``joint``; a joint no pattern matches is an error naming it."""
        for g in self.gains:
            if re.fullmatch(g.pattern, joint):
                return g.kp, g.kd
        raise ValueError(f"{self.name}: no PD gains for joint {joint!r}; patterns: {[g.pattern for g in self.gains]}")

    def standing_angle(self, joint: str) -> float:
        return next((a for pattern, a in self.standing_joints if re.fullmatch(pattern, joint)), 0.0)


def _legs(order: tuple[str, ...], parts: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(f"{leg}_{part}_joint" for leg in order for part in parts)


# Menagerie's Go2 is FL, FR, RL, RR; the SDK (and so deploy.yaml's joint_ids_map) is FR, FL, RR, RL.
GO2 = UnitreeRobot(
    name="go2",
    menagerie_name="unitree_go2",
    base_body="base",
    sdk_joints=_legs(("FR", "FL", "RR", "RL"), ("hip", "thigh", "calf")),
    gains=(JointGains(r".*", kp=25.0, kd=0.5),),
    standing_joints=((r"F._thigh_joint", 0.8), (r"R._thigh_joint", 1.0), (r".*_calf_joint", -1.5),
                     (r".L_hip_joint", 0.1), (r".R_hip_joint", -0.1)),
    standing_height=0.33,
    policy_folder="go2_velocity_fork",
    # Closer to training: with Menagerie's damping 2 and frictionloss 0.2, velocity tracking halves.
    joint_damping=0.0,
    joint_frictionloss=0.01,
    foot_geoms=("FL", "FR", "RL", "RR"),
    foot_condim=3,
)

_G1_LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
_G1_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")

# Menagerie's G1 (29 DoF) actuators are in SDK order.
G1 = UnitreeRobot(
    name="g1",
    menagerie_name="unitree_g1",
    base_body="pelvis",
    sdk_joints=(*_legs(("left", "right"), _G1_LEG),
                "waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint",
                *_legs(("left", "right"), _G1_ARM)),
    gains=(
        JointGains(r".*_hip_.*", kp=100.0, kd=2.0),
        JointGains(r".*_knee_joint", kp=150.0, kd=4.0),
        JointGains(r".*_ankle_.*", kp=40.0, kd=2.0),
        JointGains(r"waist_.*", kp=200.0, kd=5.0),
        JointGains(r".*_(shoulder|elbow|wrist)_.*", kp=40.0, kd=10.0),
    ),
    standing_joints=((r".*_hip_pitch_joint", -0.1), (r".*_knee_joint", 0.3), (r".*_ankle_pitch_joint", -0.2),
                     (r".*_shoulder_pitch_joint", 0.3), (r".*_elbow_joint", 0.97),
                     (r"left_shoulder_roll_joint", 0.25), (r"right_shoulder_roll_joint", -0.25),
                     (r"left_wrist_roll_joint", 0.15), (r"right_wrist_roll_joint", -0.15)),
    standing_height=0.79,
    policy_folder="g1_29dof_velocity_v0",
)

ROBOTS = {r.name: r for r in (GO2, G1)}


def robot_named(name: str) -> UnitreeRobot:
    try:
        return ROBOTS[name]
    except KeyError:
        raise ValueError(f"robot: expected one of {sorted(ROBOTS)}, got {name!r}") from None
