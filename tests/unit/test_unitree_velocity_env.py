"""The batched MuJoCo velocity-tracking environment that rsl-rl trains Go2/G1 policies on."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

pytest.importorskip("rsl_rl")
from torch_proxpi.priors.unitree.deploy import read_deploy  # noqa: E402
from torch_proxpi.priors.unitree.policy_files import policy_dir  # noqa: E402
from torch_proxpi.priors.unitree.velocity_env import VelocityTrackingEnv, _rotate_to_base  # noqa: E402
from torch_proxpi.tasks.unitree import GO2, QPOS_OFFSET  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture
def env():
    env = VelocityTrackingEnv(GO2, read_deploy(policy_dir(GO2.policy_folder) / "deploy.yaml"), num_envs=3,
                              episode_seconds=0.1, seed=0)
    yield env
    env.close()


def test_observations_follow_the_deploy_layout_with_sampled_commands(env):
    obs = env.get_observations()["policy"]
    assert obs.shape == (3, 45) and obs.dtype == torch.float32
    commands = obs[:, 6:9]
    ranges = torch.as_tensor(env.deploy.command_ranges, dtype=torch.float32)
    assert ((ranges[:, 0] <= commands) & (commands <= ranges[:, 1])).all()
    assert not torch.equal(commands[0], commands[1])


def test_zero_actions_keep_the_robots_up_and_episodes_time_out(env):
    for step in range(1, 6):
        obs, rewards, dones, extras = env.step(torch.zeros(3, 12))
        assert torch.isfinite(rewards).all() and rewards.shape == (3,)
        assert set(extras["log"]) >= {"/reward/track_lin_vel_xy", "/reward/termination"}
        assert extras["log"]["/reward/termination"] == 0.0
        expected = step == env.max_episode_length  # 0.1 s: 5 control steps
        assert dones.tolist() == [int(expected)] * 3 and extras["time_outs"].tolist() == [expected] * 3
    assert env.episode_length_buf.tolist() == [0, 0, 0]


def test_a_fall_ends_the_episode_with_the_penalty_and_restarts_standing(env):
    env._state[1, QPOS_OFFSET + 2] = 0.05  # base on the floor
    obs, rewards, dones, extras = env.step(torch.zeros(3, 12))
    assert dones.tolist() == [0, 1, 0]
    assert rewards[1] < -100 < rewards[0]
    assert env._state[1, QPOS_OFFSET + 2] == pytest.approx(GO2.standing_height)


def test_rotation_to_the_base_frame_matches_mujoco():
    rng = np.random.default_rng(0)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    v = rng.normal(size=3)
    expected, conjugate = np.empty(3), np.empty(4)
    mujoco.mju_negQuat(conjugate, q)
    mujoco.mju_rotVecQuat(expected, v, conjugate)
    np.testing.assert_allclose(_rotate_to_base(torch.tensor(q), torch.tensor(v)).numpy(), expected, atol=1e-12)
