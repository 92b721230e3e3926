"""FR3Env on the MuJoCo twin: the state is Menagerie's full-physics state, the arm tracks its
targets through the safety layer, and noise and latency look like a robot's."""

import mujoco
import numpy as np
import pytest
import torch

from torch_proxpi.hardware.backend import FR3_HOME
from torch_proxpi.hardware.env import FR3Env
from torch_proxpi.hardware.limits import fr3_limits
from torch_proxpi.hardware.safety import SafetyFilter
from torch_proxpi.hardware.twin import MujocoTwinBackend
from torch_proxpi.hardware.workspace import FR3Kinematics
from torch_proxpi.tasks.fr3 import target_reach
from torch_proxpi.tasks.fr3.task import PoseScene

pytestmark = pytest.mark.integration


SCENE = PoseScene.commanded(target_reach.TARGET_POS)  # the FR3 task's scene: one commanded flange pose

HOME = np.array(FR3_HOME)
TARGET = HOME + np.array([0.3, -0.25, 0.2, 0.3, -0.3, 0.25, 0.4])


def run(backend, steps, target=TARGET, control_dt=0.02):
    env = FR3Env(backend, scene=SCENE, control_dt=control_dt)
    env.reset()
    goal = torch.tensor(target, dtype=torch.get_default_dtype())[None]
    for _ in range(steps):
        env.step(goal)
    env.close()
    return env


def test_the_state_is_the_twins_own_full_physics_state():
    backend = MujocoTwinBackend()
    env = FR3Env(backend, scene=SCENE, control_dt=0.02)
    env.reset()
    for _ in range(20):
        state = env.step(torch.tensor(TARGET, dtype=torch.get_default_dtype())[None])
    full = np.empty(mujoco.mj_stateSize(backend.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(backend.model, backend.data, full, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    assert state.shape == (1, 15) and full.shape == (15,)
    assert np.allclose(state[0].double().numpy(), full, atol=1e-6)  # float32 of [time, q, dq]
    assert full[0] == pytest.approx(20 * 0.02)
    env.close()


def test_the_arm_reaches_its_target_through_the_safety_layer():
    env = run(MujocoTwinBackend(), 100)
    trace = env.trace()
    q = trace.states[0, :, 1:8].double().numpy()
    assert np.abs(q[-1] - TARGET).max() < 0.01  # position PD under gravity: a few mrad of sag
    speeds = np.abs(np.diff(q, axis=0)).max(axis=0) / 0.02
    assert np.all(speeds < 2.62)
    ee = trace.signals["ee_pos"][0, -1].double().numpy()
    assert np.allclose(ee, FR3Kinematics().pose(q[-1])[0], atol=1e-5)
    assert not env.collided().any() and trace.collision_step.item() == -1


def test_noise_and_latency_are_what_was_asked_for():
    backend = MujocoTwinBackend(noise_q=1e-3, latency=0.005, seed=3)
    backend.connect()
    filt = SafetyFilter(fr3_limits())
    filt.reset(HOME)
    true_q, measured = [], []
    for _ in range(300):
        backend.command(filt.step(TARGET))
        true_q.append(backend.data.qpos[:7].copy())
        measured.append(backend.read_state())
    true_q = np.array(true_q)
    late = np.array([m.q for m in measured[10:]]) - true_q[5:-5]  # 5 cycles old, plus the noise
    assert late.std() == pytest.approx(1e-3, rel=0.1) and abs(late.mean()) < 2e-4
    assert [m.seq for m in measured[10:13]] == [6, 7, 8]
    assert measured[10].time == pytest.approx(0.006)
    with pytest.raises(ValueError, match="latency: expected a finite number >= 0"):
        MujocoTwinBackend(latency=-1.0)
