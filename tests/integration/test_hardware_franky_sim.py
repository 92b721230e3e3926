"""The real-robot backend (franky) driving franky-sim: a MuJoCo server on localhost that speaks the
libfranka network protocol, so the code that would drive the FR3 runs unchanged.

franky-sim runs in its own process (its own GIL) as a lab's robot would. On the shared 2-core test
machine it runs at about a third of real time with irregular pauses, so the stall limit is raised
from 20 ms to 0.5 s, and the joint stiffness is 200 Nm/rad critically damped: libfranka's example
gains (600 Nm/rad on joints 1-4) went unstable there (joint 1 drifted 1.9 rad in 1.4 s of sim time).
"""
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

pytest.importorskip("franky")
pytest.importorskip("franky_sim")

from torch_proxpi.hardware.backend import ConnectionFailed  # noqa: E402
from torch_proxpi.hardware.env import FR3Env  # noqa: E402
from torch_proxpi.hardware.franky_backend import FrankyBackend  # noqa: E402
from torch_proxpi.tasks.fr3 import target_reach  # noqa: E402
from torch_proxpi.tasks.fr3.task import PoseScene  # noqa: E402

pytestmark = pytest.mark.integration

SERVER_START_TIMEOUT = 60.0  # s
MOTION_ROBOT_TIME = 3.0  # s of the robot's own clock: the server may run well behind real time
MOTION_WALL_LIMIT = 60.0  # s
SIM_STIFFNESS = [200.0] * 7  # Nm/rad, see the module docstring


SCENE = PoseScene.commanded(target_reach.TARGET_POS)  # the FR3 task's scene: one commanded flange pose


@pytest.fixture(scope="module")
def franky_sim_host():
    """Starts `franky-sim` (MuJoCo, headless) and yields the loopback address it serves."""
    server = subprocess.Popen([sys.executable, "-m", "franky_sim.run_server", "--simulator", "mujoco"],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        host, started, output = None, time.monotonic(), []
        for line in server.stdout:
            output.append(line)
            if "as the robot IP address" in line:
                host = line.split("'")[1]
                break
            if time.monotonic() - started > SERVER_START_TIMEOUT:
                break
        if host is None:
            pytest.fail("franky-sim did not start:\n" + "".join(output))
        yield host
    finally:
        server.terminate()
        server.wait(10)


def test_a_short_joint_motion_through_franky_sim(franky_sim_host):
    backend = FrankyBackend(franky_sim_host, realtime_kernel=False, stiffness=SIM_STIFFNESS, damping=None)
    env = FR3Env(backend, scene=SCENE, control_dt=0.02, max_stale=0.5)
    state = env.reset()
    start_time, start = float(state[0, 0]), state[0, 1:8].double().numpy()
    target = start + np.array([0.25, 0.0, 0.0, 0.15, 0.0, 0.0, -0.2])
    goal = torch.tensor(target, dtype=torch.get_default_dtype())[None]
    wall_limit = time.monotonic() + MOTION_WALL_LIMIT
    try:
        # Timed on the robot's clock: on a loaded machine the server's physics lags the wall clock.
        while float(state[0, 0]) - start_time < MOTION_ROBOT_TIME:
            assert time.monotonic() < wall_limit, f"franky-sim ran {float(state[0, 0]) - start_time:.2f} s of " \
                                                  f"robot time in {MOTION_WALL_LIMIT} s of wall time"
            state = env.step(goal)
    finally:
        env.close()
    q = state[0, 1:8].double().numpy()
    assert np.abs(q - target).max() < 0.02  # franky's joint impedance tracking, gravity compensated
    timing = env.timing()
    assert timing["stop_reason"] == "closed" and timing["recoveries"] == 0
    states = env.trace().states[0].double().numpy()
    assert np.all(np.diff(states[:, 0]) >= 0.0)  # robot time only moves forward
    assert not env.collided().any()


def test_an_address_without_a_robot_fails_fast_with_the_reason():
    backend = FrankyBackend("127.0.0.77", realtime_kernel=False, connect_timeout=1.0)
    started = time.monotonic()
    with pytest.raises(ConnectionFailed, match=r"no FR3 answers at 127\.0\.0\.77:1337"):
        backend.connect()
    assert time.monotonic() - started < 5.0
