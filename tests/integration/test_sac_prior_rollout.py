"""The committed SAC priors, alone on the MuJoCo plants: they reach the goal in ID and hit the OOD obstacle."""
from __future__ import annotations

import pytest
import torch

from torch_proxpi.priors import load_sac_prior
from torch_proxpi.priors.prior_only import run_prior_only
from torch_proxpi.tasks.nav2d import Nav2DTask
from torch_proxpi.tasks.reach2d import Reach2DTask

SEEDS = range(5)
HORIZON = 20

pytestmark = pytest.mark.integration


@pytest.fixture(params=[Nav2DTask, Reach2DTask], ids=["nav2d", "reach2d"])
def task(request):
    return request.param()


def test_prior_alone_reaches_the_goal_in_distribution(task):
    result = run_prior_only(task, load_sac_prior(task, horizon=1), SEEDS, ood=False)
    assert not result.collided.any()
    # 50-seed means: reach2d's prior ~0.98 (worst seed ~0.92, about 1 cm short), nav2d's ~0.999
    assert result.progress.mean() > 0.95 and (result.progress > 0.9).all(), result.progress


def test_prior_alone_collides_with_the_ood_obstacle(task):
    result = run_prior_only(task, load_sac_prior(task, horizon=1), SEEDS, ood=True)
    assert result.collided.sum() > len(SEEDS) / 2, result.collided


def test_horizon_prior_predicts_the_plant_under_its_own_plan(task):
    """U_p replayed open loop on MuJoCo ends where the twin said it would (the plan is feasible as predicted)."""
    prior = load_sac_prior(task, horizon=HORIZON)
    env = task.make_env(SEEDS, ood=False)
    state = env.reset()
    with torch.no_grad():
        plan = prior(state, env.scene)
        predicted = state
        for t in range(HORIZON):
            predicted = prior.dynamics.step(predicted, plan[:, t])
            reached = env.step(plan[:, t])
    torch.testing.assert_close(reached, predicted, rtol=1e-3, atol=1e-3)
    assert prior.log_prob(state, env.scene, plan[:, None]).shape == (len(SEEDS), 1)
