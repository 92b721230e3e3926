"""The real FR3 through franky (``pip install 'torch-proxpi[robot]'``: franky-control 2.0.0).

Control runs in franky's C++ thread at 1 kHz: a ``JointImpedanceTrackingMotion`` (a joint
impedance controller with gravity and Coriolis compensation) tracks the reference this backend
sets once per servo tick, the safety-filtered joint position and velocity. The same code drives
franky-sim's MuJoCo server on localhost (``realtime_kernel=False`` there).
"""
from __future__ import annotations

import socket

import numpy as np

from torch_proxpi.hardware.backend import ConnectionFailed, RobotState
from torch_proxpi.hardware.limits import SERVO_DT
from torch_proxpi.hardware.safety import SafeTarget, require_safe

FCI_PORT = 1337  # libfranka's command port on the robot (TCP)
# libfranka examples/joint_impedance_control.cpp (commit 155ddac): gains of its FR3 joint impedance
# controller [Nm/rad], [Nm s/rad].
STIFFNESS = (600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0)
DAMPING = (50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0)
_ERROR_MODES = ("Reflex", "UserStopped")


def _import_franky():
    try:
        import franky
    except ImportError as error:
        raise ConnectionFailed("the real-robot backend needs the franky-control package: "
                               "pip install 'torch-proxpi[robot]' (franky-control==2.0.0)") from error
    return franky


class FrankyBackend:
    """``host``: the FR3's FCI address (the robot's second network port, e.g. 172.16.0.2);
    ``realtime_kernel``: refuse to run without a real-time (PREEMPT_RT) kernel, as libfranka
    recommends (False only for franky-sim); ``stiffness`` / ``damping``: joint impedance gains
    (``damping=None``: franky's critical damping 2 sqrt(stiffness)); ``connect_timeout``: seconds to
    wait for the robot's command port before giving up (libfranka alone would wait a minute)."""

    name = "franky"
    period = SERVO_DT
    realtime = True

    def __init__(self, host: str, realtime_kernel: bool = True, stiffness=STIFFNESS, damping=DAMPING,
                 connect_timeout: float = 3.0):
        self.host = host
        self.realtime_kernel = realtime_kernel
        self.stiffness = np.array(stiffness, dtype=np.float64)
        self.damping = None if damping is None else np.array(damping, dtype=np.float64)
        for label, gains in (("stiffness", self.stiffness), ("damping", self.damping)):
            if gains is not None and (gains.shape != (7,) or not np.all(np.isfinite(gains)) or np.any(gains < 0.0)):
                raise ValueError(f"{label}: expected 7 finite gains >= 0, got {gains.tolist()}")
        self.connect_timeout = connect_timeout
        self._franky = None
        self._robot = None
        self._motion = None

    def connect(self) -> None:
        franky = _import_franky()
        try:
            socket.create_connection((self.host, FCI_PORT), timeout=self.connect_timeout).close()
        except OSError as error:
            raise ConnectionFailed(
                f"franky: no FR3 answers at {self.host}:{FCI_PORT} within {self.connect_timeout} s ({error}); "
                f"check the cable to the robot's control port, this PC's static address on its subnet, "
                f"and that FCI is activated in Desk") from error
        config = franky.RealtimeConfig.Enforce if self.realtime_kernel else franky.RealtimeConfig.Ignore
        try:
            self._robot = franky.Robot(self.host, realtime_config=config)
        except franky.RealtimeException as error:
            raise ConnectionFailed(f"franky: {error}; run on a PREEMPT_RT kernel (hardware/README.md)") from error
        except Exception as error:  # NetworkException, IncompatibleVersionException, ...
            raise ConnectionFailed(f"franky: cannot connect to the FR3 at {self.host}: "
                                   f"{type(error).__name__}: {error}") from error
        self._franky = franky

    def read_state(self) -> RobotState:
        s = self._robot.state
        mode = s.robot_mode.name
        error = None
        if self._robot.has_errors:
            error = str(s.current_errors)
        elif mode in _ERROR_MODES:
            error = mode
        collision = bool(np.any(s.joint_collision) or np.any(s.cartesian_collision))
        return RobotState(s.time.to_sec(), np.array(s.q), np.array(s.dq), s.time.to_msec(), error, collision)

    def command(self, target: SafeTarget) -> None:
        target = require_safe(target)
        franky = self._franky
        reference = franky.JointReference(q=target.q, dq=target.dq)
        if self._motion is None:  # first command (again after a recovery): start tracking from it
            self._motion = franky.JointImpedanceTrackingMotion(stiffness=self.stiffness, damping=self.damping)
            self._motion.set_reference(reference)
            self._robot.move(self._motion, asynchronous=True)
        else:
            self._motion.set_reference(reference)

    def recover(self) -> bool:
        self._motion = None
        try:
            return bool(self._robot.recover_from_errors())
        except Exception:  # recovery refused (e.g. the user stop is still pressed)
            return False

    def stop(self) -> None:
        if self._robot is None or self._motion is None:
            return
        self._motion = None
        self._robot.stop()
        try:
            self._robot.join_motion(timeout=1.0)
        except self._franky.ControlException:
            pass  # "Move command preempted": the stop itself ends the motion that way
