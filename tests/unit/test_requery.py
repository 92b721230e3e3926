"""prior.requery_every: the plan of the last query shifted in time, a fresh one every H control steps."""
from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_module
from torch import Tensor, nn

from torch_proxpi.contract.prior import has_episode_memory, has_log_prob
from torch_proxpi.priors.requery import RequeriedPrior, requeried


class CountingPrior(nn.Module):
    """U_p[b, t] = 100 * query + 10 * t + state[b]: each plan says which query made it and from which state."""

    horizon, action_dim, source_files = 4, 1, (Path("counting.pt"),)

    def __init__(self):
        super().__init__()
        self.calls, self.resets = 0, []

    def reset(self, batch_size, seeds):
        self.calls = 0
        self.resets.append((batch_size, list(seeds)))

    def forward(self, state: Tensor, scene=None) -> Tensor:
        self.calls += 1
        steps = torch.arange(self.horizon, dtype=state.dtype)
        return (100.0 * self.calls + 10.0 * steps[None, :] + state[:, :1]).unsqueeze(-1)


class LikelihoodPrior(CountingPrior):
    def log_prob(self, state, scene, samples):
        return -samples.square().sum(dim=(-1, -2))


def run(prior, steps: int, batch: int = 2) -> list[Tensor]:
    prior.reset(batch, list(range(batch)))
    return [prior(torch.full((batch, 3), float(k)), None) for k in range(steps)]


def test_requery_every_one_is_the_prior_itself():
    prior = CountingPrior()
    assert requeried(prior, 1) is prior


def test_plan_is_shifted_between_queries_and_drawn_fresh_every_h_steps():
    inner = CountingPrior()
    plans = run(RequeriedPrior(inner, requery_every=3), steps=7)
    assert inner.calls == 3  # steps 0, 3, 6
    first = plans[0][0, :, 0].tolist()
    assert first == [100.0, 110.0, 120.0, 130.0]
    # one step later: the executed step dropped, the last action held (the receding-horizon shift)
    assert plans[1][0, :, 0].tolist() == [110.0, 120.0, 130.0, 130.0]
    assert plans[2][0, :, 0].tolist() == [120.0, 130.0, 130.0, 130.0]
    # step 3: a fresh query from the state then (3.0), second query
    assert plans[3][0, :, 0].tolist() == [203.0, 213.0, 223.0, 233.0]
    assert plans[5][0, :, 0].tolist() == [223.0, 233.0, 233.0, 233.0]
    assert plans[6][1, :, 0].tolist() == [306.0, 316.0, 326.0, 336.0]


def test_a_horizon_longer_than_the_plan_holds_its_last_action():
    plans = run(RequeriedPrior(CountingPrior(), requery_every=20), steps=8)
    assert plans[7][0, :, 0].tolist() == [130.0] * 4


def test_a_carried_plan_is_episode_memory():
    assert not has_episode_memory(CountingPrior()) and has_episode_memory(RequeriedPrior(CountingPrior(), 3))


def test_problems_are_requeried_on_their_own_schedule():
    inner = CountingPrior()
    prior = RequeriedPrior(inner, requery_every=2)
    prior.reset(2, [0, 1])
    state = torch.zeros(2, 3)
    prior(state, None)
    prior._age[1] = 1  # problem 1 is one step further along its plan than problem 0
    second = prior(state, None)
    assert second[0, :, 0].tolist() == [110.0, 120.0, 130.0, 130.0]  # shifted
    assert second[1, :, 0].tolist() == [200.0, 210.0, 220.0, 230.0]  # due: fresh
    third = prior(state, None)
    assert third[0, :, 0].tolist() == [300.0, 310.0, 320.0, 330.0]
    assert third[1, :, 0].tolist() == [210.0, 220.0, 230.0, 230.0]


def test_reset_starts_every_problem_with_a_fresh_query():
    inner = CountingPrior()
    prior = RequeriedPrior(inner, requery_every=5)
    run(prior, steps=3)
    plans = run(prior, steps=2, batch=3)
    assert inner.resets[-1] == (3, [0, 1, 2])
    assert plans[0].shape == (3, 4, 1) and plans[0][0, 0, 0] == 100.0
    assert prior.episode_info() == {"queries": 1}


def test_a_batch_that_changed_size_without_reset_is_refused():
    prior = RequeriedPrior(CountingPrior(), requery_every=2)
    run(prior, steps=1, batch=2)
    with pytest.raises(ValueError, match="call reset"):
        prior(torch.zeros(3, 3), None)


def test_the_wrapper_offers_a_likelihood_only_where_the_prior_has_one():
    assert not has_log_prob(requeried(CountingPrior(), 4))
    wrapped = requeried(LikelihoodPrior(), 4)
    assert has_log_prob(wrapped)
    assert wrapped.log_prob(None, None, torch.ones(2, 3, 4, 1)).tolist() == [[-4.0] * 3] * 2
    assert wrapped.horizon == 4 and wrapped.action_dim == 1 and wrapped.source_files == (Path("counting.pt"),)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "20"])
def test_bad_requery_every_is_refused_with_its_value(bad):
    with pytest.raises(ValueError, match="requery_every"):
        requeried(CountingPrior(), bad)


@pytest.mark.parametrize("prior", ["sac", "flow", "flow_plain", "unitree", "rsl_rl", "act"])
def test_every_prior_config_has_requery_every_and_the_builder_leaves_it_out(prior):
    from torch_proxpi.priors.prior_config import learned_prior_config

    with initialize_config_module(config_module="torch_proxpi.conf", version_base=None):
        required = ["prior.checkpoint=model.pt", "prior.deploy=deploy.yaml"] if prior == "rsl_rl" else []
        cfg = compose(config_name=f"prior/{prior}", overrides=["prior.requery_every=20", *required])
    assert cfg.prior.requery_every == 20
    assert "requery_every" not in learned_prior_config(cfg.prior)
