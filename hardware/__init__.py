"""The FR3 behind the same Env API as the simulator (hardware/README.md).

``FR3Env`` over one of three backends: ``FrankyBackend`` (the real robot, franky-control),
``MujocoTwinBackend`` (Menagerie's FR3 run as if it were the robot) and ``FakeBackend`` (fault
injection for tests). Every command passes the ``SafetyFilter``; nothing else reaches a backend.
"""
from torch_proxpi.hardware.backend import (FR3_HOME, ConnectionFailed, HardwareError, RobotBackend,
                                           RobotNotReady, RobotState, RobotStopped)
from torch_proxpi.hardware.env import FR3Env
from torch_proxpi.hardware.fake import FakeBackend, Faults
from torch_proxpi.hardware.franky_backend import FrankyBackend
from torch_proxpi.hardware.limits import JointLimits, fr3_limits
from torch_proxpi.hardware.safety import SafeTarget, SafetyFilter
from torch_proxpi.hardware.twin import MujocoTwinBackend
from torch_proxpi.hardware.workspace import FR3Kinematics, Workspace

__all__ = ["FR3_HOME", "ConnectionFailed", "FR3Env", "FR3Kinematics", "FakeBackend", "Faults", "FrankyBackend",
           "HardwareError", "JointLimits", "MujocoTwinBackend", "RobotBackend", "RobotNotReady", "RobotState",
           "RobotStopped", "SafeTarget", "SafetyFilter", "Workspace", "fr3_limits"]
