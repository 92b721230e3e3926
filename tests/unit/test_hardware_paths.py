"""The safety checks between the target endpoints: the workspace box along the interpolated and the homing
path, the watchdog in lock-step, the tracking check (measured against commanded joint positions), and plan
time that leaves the runner's diagnostics out."""
import time

import numpy as np
import pytest

from torch_proxpi.hardware.backend import FR3_HOME, RobotNotReady, RobotStopped
from torch_proxpi.hardware.fake import FakeBackend, Faults
from torch_proxpi.hardware.servo import ServoLoop
from torch_proxpi.hardware.workspace import FR3Kinematics, Workspace

from .test_hardware_env import HOME, LIMITS, action, make_env
from .test_hardware_safety import assert_within_limits

# Joint 1 swings the flange on a circle about the base: at -1 and +1 rad it is at x = 0.300 m, at 0 at x = 0.555 m.
LEFT, RIGHT = np.r_[-1.0, HOME[1:]], np.r_[1.0, HOME[1:]]
NARROW = Workspace(low=(-0.85, -0.85, 0.05), high=(0.45, 0.85, 1.25))  # both ends inside, the middle outside


def test_a_target_inside_the_box_whose_path_leaves_it_is_refused():
    kinematics = FR3Kinematics()
    assert NARROW.violation(RIGHT, LIMITS, kinematics) is None  # the endpoint check alone accepts it
    reason = NARROW.path_violation(LEFT, RIGHT, LIMITS, kinematics)
    assert "the path to the joint target passes the flange through" in reason and "outside the workspace box" in reason
    assert NARROW.path_violation(LEFT, LEFT + 0.01, LIMITS, kinematics) is None
    env, backend = make_env(initial_q=LEFT, workspace=NARROW)
    env.reset()
    for _ in range(5):
        env.step(action(RIGHT))
    assert env.trace().signals["target_rejected"][0, 1:].all()
    assert np.abs(np.array(backend.commands) - LEFT).max() == 0.0  # held where it stood
    env.close()


def test_a_homing_move_whose_path_leaves_the_box_is_refused_before_anything_moves():
    env, backend = make_env(initial_q=LEFT, workspace=NARROW, start_q=RIGHT)
    with pytest.raises(RobotNotReady, match="the move to start_q: the path to the joint target passes"):
        env.reset()
    assert backend.commands == []


def test_homing_follows_the_straight_joint_path_it_checked():
    start = HOME + np.array([0.4, -0.3, 0.2, 0.3, -0.5, 0.4, 0.6])
    env, backend = make_env(start_q=start)
    env.reset()
    commands = np.array(backend.commands)
    direction = (start - HOME) / np.linalg.norm(start - HOME)
    along = (commands - HOME) @ direction
    off_path = np.linalg.norm(commands - HOME - along[:, None] * direction, axis=1)
    assert off_path.max() < 0.02  # rad: the filter tracks the slow straight reference
    env.close()


def test_the_watchdog_holds_in_lock_step_when_the_robot_is_stepped_without_a_new_target():
    backend = FakeBackend()
    backend.connect()
    loop = ServoLoop(backend, LIMITS, control_dt=0.01)  # deadline 15 ms
    loop.start()
    loop.publish(HOME + 0.3)
    for _ in range(30):  # 300 ms of robot time on the one target
        loop.wait_for_boundary()
    assert len(loop.missed_deadlines) == 1 and loop.held_ticks > 0
    commands = np.array(backend.commands)
    assert np.abs(commands[-1] - commands[-2]).max() < 1e-6  # braked to rest (settling by 1e-8 rad a tick) ...
    assert np.all(commands[-1] < HOME + 0.3 - 0.05)  # ... short of the target: held, not followed
    assert_within_limits(commands, HOME)
    loop.shutdown("done")


def test_an_arm_that_stops_following_its_commands_is_stopped_with_the_reason():
    env, backend = make_env(Faults(blocked_from=40), max_tracking_error=0.05)
    env.reset()
    with pytest.raises(RobotStopped, match=r"tracking error: joint \d measured at .* > max_tracking_error 0.05 rad"):
        for _ in range(50):
            env.step(action(HOME + 0.5))
    assert backend.stopped and 0.05 < env.timing()["tracking_error_rad"] < 0.06
    env.close()


def test_an_arm_that_follows_keeps_its_tracking_error_on_record_and_runs_on():
    env, _ = make_env()
    env.reset()
    for _ in range(30):
        env.step(action(HOME + 0.2))
    timing = env.timing()
    assert timing["stop_reason"] is None and timing["tracking_error_rad"] == 0.0  # the fake reaches each command
    env.close()


def test_a_bad_tracking_limit_is_named():
    with pytest.raises(ValueError, match="max_tracking_error: expected a positive angle"):
        make_env(max_tracking_error=0.0)


def test_time_off_the_control_path_is_left_out_of_the_plan_time():
    env, _ = make_env()
    env.reset()
    with env.off_control_path():  # the runner's diagnostics
        time.sleep(0.05)
    env.step(action(HOME))
    time.sleep(0.05)  # planning
    env.step(action(HOME))
    plans = env.trace().signals["plan_s"][0, 1:].numpy()
    assert plans[0] < 0.04 and plans[1] >= 0.05
    env.close()
