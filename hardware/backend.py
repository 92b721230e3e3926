"""What every FR3 backend offers (the real robot, the MuJoCo twin, the fault-injecting fake).

A backend is the robot behind one small protocol: ``connect``, ``read_state``, ``command`` (joint
targets, :class:`~torch_proxpi.hardware.safety.SafeTarget` only), ``recover`` and ``stop``. The servo
loop calls it once per control cycle (``period``, 1 ms on the FR3).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from torch_proxpi.contract.task import EpisodeStopped, PlantError
from torch_proxpi.hardware.safety import SafeTarget

FR3_HOME = (0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853)  # Menagerie fr3.xml keyframe "home" [rad]


class HardwareError(PlantError):
    """The robot or its connection refused to run; nothing was commanded."""


class ConnectionFailed(HardwareError):
    """The backend could not reach the robot (network, library, robot off)."""


class RobotNotReady(HardwareError):
    """The robot is connected but in no state to move (an error to clear, a joint out of range)."""


class RobotStopped(HardwareError, EpisodeStopped):
    """The episode ended early; the robot was braked to a stop. ``reason`` says why (the runner records it)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class RobotState:
    """One state message of the robot.

    time:      robot clock [s]
    q, dq:     measured joint positions [7] rad and velocities [7] rad/s
    seq:       message counter; a repeated value means no new message arrived this cycle
    error:     the robot's error or reflex (e.g. "joint_reflex") while it has one, else None
    collision: the robot reports contact with its surroundings (its collision thresholds)
    """

    time: float
    q: np.ndarray
    dq: np.ndarray
    seq: int
    error: str | None = None
    collision: bool = False


class RobotBackend(Protocol):
    name: str
    period: float  # control cycle [s] the backend expects a command in
    realtime: bool  # runs on its own clock, so the servo loop paces itself on wall time

    def connect(self) -> None:
        """Reach the robot; raises ConnectionFailed. Moves nothing."""

    def read_state(self) -> RobotState:
        """The latest state message (a real robot's arrive at 1 kHz; the loop detects repeats)."""

    def command(self, target: SafeTarget) -> None:
        """Send one filtered joint target; anything but a SafeTarget raises TypeError."""

    def recover(self) -> bool:
        """Clear a reflex / error (automatic error recovery); True when the robot can move again."""

    def stop(self) -> None:
        """End motion control; the robot holds where it is (brakes on a real FR3)."""
