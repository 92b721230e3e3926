"""prior=sac_obstacle's input: nav2d's observation plus the nearest obstacle seen from the body (zeros without one)."""
import math

import pytest
import torch

from torch_proxpi.priors import load_actor, save_actor
from torch_proxpi.priors.observation import policy_observation
from torch_proxpi.priors.tanh_gaussian_actor import TanhGaussianActor
from torch_proxpi.tasks.nav2d import Nav2DTask
from torch_proxpi.tasks.planar_task import PlanarScene


def state(x, y, yaw):
    return torch.tensor([[x, y, yaw, 0.0, 0.0, 0.0]])


def test_the_nearest_obstacle_is_seen_in_the_body_frame_and_absent_ones_are_zeros():
    task = Nav2DTask()
    goal = torch.tensor([[3.0, 0.0]])
    free = task.obstacle_observation(state(0, 0, 0), PlanarScene(goal, torch.zeros(1, 0, 3)))
    assert free.shape == (1, 8) and torch.equal(free[:, :5], task.observation(state(0, 0, 0), PlanarScene(goal, torch.zeros(1, 0, 3))))
    assert not free[:, 5:].any()
    # Two obstacles, the one at (1, 1) nearer by clearance; the robot faces +y, so it is ahead and to the right.
    scene = PlanarScene(goal, torch.tensor([[[4.0, 0.0, 0.5], [1.0, 1.0, 0.3]]]))
    seen = task.obstacle_observation(state(0, 0, math.pi / 2), scene)
    torch.testing.assert_close(seen[0, 5:], torch.tensor([1.0, -1.0, 0.3]))
    samples = state(0, 0, math.pi / 2)[:, None].expand(1, 4, 6)  # extra axes (samples) pass through
    torch.testing.assert_close(task.obstacle_observation(samples, scene)[:, 2], seen)


def test_a_checkpoint_loads_only_with_the_observation_it_was_trained_on(tmp_path):
    actor = TanhGaussianActor(8, torch.full((3,), -1.0), torch.full((3,), 1.0), net_arch=(4,))
    path = save_actor(tmp_path / "prior.pt", actor, "nav2d", {}, observation="obstacle_observation")
    load_actor(path, "nav2d", observation="obstacle_observation")
    with pytest.raises(ValueError, match="obstacle_observation, expected observation"):
        load_actor(path, "nav2d")
    with pytest.raises(ValueError, match="observation='lidar'"):
        policy_observation(Nav2DTask(), "lidar")


def test_prior_sac_obstacle_loads_the_committed_checkpoint_and_sees_the_obstacle():
    from hydra import compose, initialize_config_module
    from hydra.utils import instantiate

    from torch_proxpi.priors.prior_config import learned_prior_config

    with initialize_config_module(config_module="torch_proxpi.conf", version_base=None):
        cfg = compose(config_name="config", overrides=["task=nav2d", "prior=sac_obstacle"])
    task = instantiate(cfg.task, _convert_="all")
    prior = instantiate(learned_prior_config(cfg.prior), task=task, horizon=4)
    assert prior.policy.obs_dim == 8
    goal = torch.tensor([[3.0, 0.0]])
    free = prior(state(0, 0, 0), PlanarScene(goal, torch.zeros(1, 0, 3)))
    blocked = prior(state(0, 0, 0), PlanarScene(goal, torch.tensor([[[1.5, 0.1, 0.3]]])))
    assert free.shape == (1, 4, 3) and not torch.allclose(free, blocked)
