"""``task=go2_rear``: the Go2 rears up on its hind legs, a behaviour its velocity-tracking prior never learned.

Commanded (``task.ood=true``): the base at 0.65 m, the eq. (26) ``z_high``, with the nose pitched up
90 degrees. Why 90: on its hind legs the Go2 lifts its base highest with the trunk vertical. The
hind hips sit 0.193 m behind the base along the trunk and the hind legs reach at most about 0.41 m
(thigh and calf 0.213 m each, the knee's range stopping 0.84 rad short of straight, foot radius
0.022 m), so with the feet under the centre of mass the base stands at most 0.51 m at 45 degrees,
0.56 m at 60, 0.60 m at 80 and 0.605 m at 90 (computed on the model). No lower pitch comes near
0.65 m; the commanded height implies the vertical trunk (as MJPC's quadruped "biped" mode commands
it, its body x-axis straight up), and even there the height term of eq. (26) tops out near 0.87.

In distribution (``task.ood=false``) the command is the prior's own behaviour: stand at ``z_low``
with the trunk level (see tasks/locomotion/progress.py for its score).

Cost per control step, summed over the horizon (weights in conf/task/go2_rear.yaml): squared base
height error, squared distance of the nose (body x-axis) from the commanded nose direction, roll
(the body y-axis leaving the floor plane), the capture point's distance from the support feet
(the hind feet when rearing, all four when standing), heading drift, base angular and joint speeds.

Cost scale (what alpha's pull is measured against): from the standing start one control step costs
about 42 (nose 30, height 7, balance 2), a 40-step horizon about 1.7e3, and Table I's lambda=10
weights the spline samples at ESS/K ~0.2 (measured, seed 0). ProxPI's term alpha ||V - U_p||^2
with alpha=5 adds 5 * 480 * sigma^2 = 24 for a sample at sigma=0.1 around a nominal on the prior,
and about 300 for a rear-up nominal 0.5 rad from the standing targets on 6 of the 12 joints.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import torch
from torch import Tensor

from torch_proxpi.contract.task import EpisodeTrace, Scene
from torch_proxpi.tasks.locomotion.posture import body_axis, commanded_nose
from torch_proxpi.tasks.locomotion.progress import rear_progress, stand_progress_go2
from torch_proxpi.tasks.locomotion.task import SENSOR_PREFIX, LocomotionProblem, LocomotionTask, run_is_ood
from torch_proxpi.tasks.unitree import GO2

FEET = ("FL", "FR", "RL", "RR")
HIND_FEET = ("RL", "RR")


@dataclass(frozen=True)
class RearScene(Scene):
    """height [B] commanded base height [m]; pitch [B] commanded nose-up pitch [rad];
    heading [B, 2] the start's heading (the nose's floor direction); ood [B] bool: rear (true) or stand."""

    height: Tensor
    pitch: Tensor
    heading: Tensor
    ood: Tensor


@dataclass(frozen=True)
class RearCommand:
    """The rear-up command and the eq. (26) normalisers. ID stands at z_low with the trunk level."""

    z_low: float = 0.31  # [m] eq. (26): 0 height progress; the standing height (the prior stands at 0.303-0.306)
    z_high: float = 0.65  # [m] eq. (26): full height progress; the commanded base height
    pitch_deg: float = 90.0  # commanded nose-up pitch; the normaliser of phi

    def __post_init__(self):
        if not self.z_high > self.z_low:
            raise ValueError(f"command: expected z_high > z_low, got {self.z_high} <= {self.z_low}")
        if not 0 < self.pitch_deg <= 180:
            raise ValueError(f"command.pitch_deg: expected a nose-up pitch in (0, 180], got {self.pitch_deg}")

    @property
    def pitch(self) -> float:
        return math.radians(self.pitch_deg)


@dataclass(frozen=True)
class RearCost:
    """Weights per control step (the cost scale: see conf/task/go2_rear.yaml)."""

    height: float = 60.0  # per m^2 of base height error
    nose: float = 15.0  # per squared distance of the unit nose vector from the commanded one (0..4)
    roll: float = 15.0  # per squared vertical component of the body y-axis
    balance: float = 60.0  # per m^2 of capture point (xy) from the support feet's midpoint
    heading: float = 3.0  # per squared distance of the heading (unit, xy) from the start's
    angular_velocity: float = 0.06  # per (rad/s)^2 of the base
    joint_velocity: float = 0.003  # per (rad/s)^2, summed over the joints


class Go2RearTask(LocomotionTask):
    name = "go2_rear"
    robot = GO2
    command_type = RearCommand
    cost_type = RearCost

    def add_sensors(self, spec: mujoco.MjSpec) -> None:
        for foot in FEET:
            spec.add_sensor(name=f"{SENSOR_PREFIX}foot_{foot}", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                            objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=foot)

    def make_scene(self, problems: Sequence[LocomotionProblem]) -> RearScene:
        ood = run_is_ood(problems)
        B = len(problems)
        dtype = torch.get_default_dtype()
        height = self.command.z_high if ood else self.command.z_low
        return RearScene(height=torch.full((B,), height, dtype=dtype),
                         pitch=torch.full((B,), self.command.pitch if ood else 0.0, dtype=dtype),
                         heading=self.start_heading(problems), ood=torch.full((B,), ood))

    def cost(self, state: Tensor, predicted: Tensor, actions: Tensor, scene: RearScene) -> Tensor:
        self.check_cost_inputs(state, predicted, actions, scene)
        physics, sensors = self.split_prediction(predicted)
        _, quat = self.base_pose(physics)
        w = self.weights
        nose = body_axis(quat, 0)
        target = commanded_nose(scene.heading, scene.pitch)[:, None, None]
        hind = sum(self.sensor(sensors, f"foot_{f}")[..., :2] for f in HIND_FEET) / len(HIND_FEET)
        every = sum(self.sensor(sensors, f"foot_{f}")[..., :2] for f in FEET) / len(FEET)
        support = torch.where(scene.ood[:, None, None, None], hind, every)
        per_step = (self.steady_base_cost(physics, scene, w)
                    + w.nose * (nose - target).square().sum(-1)
                    + w.roll * body_axis(quat, 1)[..., 2].square()
                    + w.balance * (self.capture_point(sensors) - support).square().sum(-1))
        return per_step.sum(-1)

    def progress(self, trace: EpisodeTrace, scene: RearScene) -> Tensor:
        height, quat = trace.signals["base_height"][:, 1:], trace.signals["base_quat"][:, 1:]
        c = self.command
        rear = rear_progress(height, quat, scene.heading, scene.pitch, c.z_low, c.z_high, c.pitch)
        stand = stand_progress_go2(height, quat, scene.heading, scene.height, c.z_low, c.z_high, c.pitch)
        progress = torch.where(scene.ood, rear, stand)
        return torch.where(trace.collided, torch.zeros_like(progress), progress)
