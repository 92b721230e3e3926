"""The prior family of eq. 28: a lerp between a reference MPPI plan and the learned prior."""
import pytest
import torch
from torch import nn

from torch_proxpi import MPPI
from torch_proxpi.contract.prior import uses_planning_model
from torch_proxpi.priors.interpolation import InterpolatedPrior, ReferencePlanner
from torch_proxpi.priors.requery import RequeriedPrior
from torch_proxpi.shift import shift_nominal

T, NU = 4, 2


class ConstantPrior(nn.Module):
    horizon, action_dim, source_files = T, NU, ()

    def __init__(self):
        super().__init__()
        self.calls = 0

    def reset(self, batch_size, seeds):
        pass

    def forward(self, state, scene):
        self.calls += 1
        return torch.ones(state.shape[0], T, NU)


def plan_cost(state, V):
    # Single integrator towards the goal at the origin: the reference plan pulls the state back.
    return (state[:, None, None, :] + 0.1 * V.cumsum(dim=2)).square().sum(dim=(-2, -1))


def reference(reading="carried", iterations=None, batch=2):
    planner = ReferencePlanner(MPPI(horizon=T, action_dim=NU, num_samples=256, sigma=0.5, temperature=0.05,
                                    rollout_cost=plan_cost), reading, iterations)
    planner.reset(batch, seeds=range(batch))
    return planner


@pytest.mark.parametrize("rho", [0.0, 0.3, 1.0])
def test_the_prior_is_the_lerp_of_reference_and_learned(rho):
    state, scene = torch.ones(2, NU), None
    prior = InterpolatedPrior(reference(), ConstantPrior(), rho)
    expected_reference = reference()(state, scene)
    assert torch.allclose(prior(state, scene), torch.lerp(expected_reference, torch.ones(2, T, NU), rho))


def test_an_endpoint_of_zero_weight_is_not_computed():
    state, learned = torch.ones(2, NU), ConstantPrior()
    only_learned = InterpolatedPrior(reference(), learned, 1.0)
    only_learned(state, None)
    assert torch.equal(only_learned.reference.controller.nominal, torch.zeros(2, T, NU))  # no reference replan
    InterpolatedPrior(reference(), learned, 0.0)(state, None)
    assert learned.calls == 1


@pytest.mark.parametrize("rho, uses", [(0.0, True), (0.3, True), (1.0, False)])
def test_a_reference_that_runs_rolls_out_on_the_planning_model(rho, uses):
    # The runner then queries it before the controller's rollout, never beside it.
    prior = InterpolatedPrior(reference(), ConstantPrior(), rho)
    assert uses_planning_model(prior) is uses and not uses_planning_model(ConstantPrior())
    assert uses_planning_model(RequeriedPrior(prior, 3)) is uses


def test_the_carried_reference_carries_its_plan_to_the_next_replan():
    planner, state = reference("carried", iterations=2), torch.ones(2, NU)
    first = planner(state, None)
    assert torch.all(first.mean(dim=1) < 0)  # heads for the origin
    assert torch.equal(planner.controller.nominal, shift_nominal(first))


@pytest.mark.parametrize("reading, independent", [("fresh", True), ("carried", False)])
def test_only_the_fresh_reference_plans_independently_of_its_previous_replan(reading, independent):
    # Two planners on the same noise stream plan first from different states, then from the same one.
    here, there, now = torch.ones(2, NU), -torch.ones(2, NU), torch.full((2, NU), 0.5)
    a, b = reference(reading), reference(reading)
    a(here, None), b(there, None)
    assert torch.equal(a(now, None), b(now, None)) == independent


def test_a_fresh_solve_improves_with_its_iterations():
    state = torch.ones(2, NU)
    costs = [plan_cost(state, reference("fresh", n)(state, None)[:, None]).mean() for n in (1, 4, 16)]
    assert costs[0] > costs[1] > costs[2]


@pytest.mark.parametrize("reading, own", [("carried", 1), ("fresh", T)])
def test_each_reading_has_its_own_iteration_count_by_default(reading, own):
    state = torch.ones(2, NU)
    assert reference(reading).iterations == own
    assert torch.equal(reference(reading)(state, None), reference(reading, own)(state, None))


def test_a_fresh_reference_leaves_no_plan_of_its_own():
    planner = reference("fresh", iterations=3)
    planner(torch.ones(2, NU), None)
    assert torch.equal(planner.controller.nominal, torch.zeros(2, T, NU))


@pytest.mark.parametrize("reading, iterations, match", [("shifted", 1, "reference must be one of"),
                                                        ("fresh", 0, "reference_iterations must be"),
                                                        ("fresh", 2.0, "reference_iterations must be")])
def test_a_bad_reference_setting_is_rejected(reading, iterations, match):
    with pytest.raises(ValueError, match=match):
        reference(reading, iterations)


def test_rho_outside_zero_one_is_rejected():
    with pytest.raises(ValueError, match="rho must be in"):
        InterpolatedPrior(reference(), ConstantPrior(), 1.5)
