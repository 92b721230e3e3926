"""Which FR3 an ``FR3Env`` drives, from plain settings: the MuJoCo twin or the real robot through franky."""
from __future__ import annotations

import importlib.util
from dataclasses import dataclass

import numpy as np

from torch_proxpi.hardware.backend import RobotBackend
from torch_proxpi.hardware.franky_backend import FrankyBackend
from torch_proxpi.hardware.twin import MujocoTwinBackend

ROBOTS = ("twin", "franky")


@dataclass(frozen=True)
class TwinSettings:
    """The MuJoCo twin as a robot: ``realtime`` paces it on wall time (otherwise the robot waits for the
    planner: deterministic); noise std on the measured joints [rad, rad/s], seeded by the episode's seed;
    measurement ``latency`` [s]."""

    realtime: bool = False
    noise_q: float = 0.0
    noise_dq: float = 0.0
    latency: float = 0.0


@dataclass(frozen=True)
class FrankySettings:
    """The real robot through franky: ``realtime_kernel`` refuses to run without a PREEMPT_RT kernel (false
    only for franky-sim); ``stiffness`` [Nm/rad] of the joint impedance, critically damped (None: libfranka's
    example gains, hardware/franky_backend.py)."""

    realtime_kernel: bool = True
    stiffness: tuple[float, ...] | None = None


def open_robot(robot: str, seed: int, start: np.ndarray, twin: TwinSettings, franky: FrankySettings,
               host: str | None) -> RobotBackend:
    """The backend of ``robot`` (one of ROBOTS); the twin starts at rest at ``start`` (a robot is homed
    there by FR3Env) with its measurement noise seeded by ``seed``."""
    if robot == "twin":
        return MujocoTwinBackend(initial_q=start, realtime=twin.realtime, noise_q=twin.noise_q,
                                 noise_dq=twin.noise_dq, latency=twin.latency, seed=seed)
    if robot != "franky":
        raise ValueError(f"robot: expected one of {list(ROBOTS)}, got {robot!r}")
    if importlib.util.find_spec("franky") is None:
        raise ValueError("the franky robot needs the franky-control package: "
                         "pip install -c constraints.txt -e '.[robot]' (hardware/README.md)")
    gains = {} if franky.stiffness is None else {"stiffness": franky.stiffness, "damping": None}
    return FrankyBackend(host, realtime_kernel=franky.realtime_kernel, **gains)
