"""The prior family of eq. 28: a lerp between a reference MPPI plan and the learned prior."""
import pytest
import torch
from torch import nn

from torch_proxpi import MPPI
from torch_proxpi.horizon import shift_nominal
from torch_proxpi.priors.interpolation import InterpolatedPrior, ReferencePlanner

T, NU = 4, 2


class ConstantPrior(nn.Module):
    horizon, action_dim, source_files = T, NU, ()

    def reset(self, batch_size, seeds):
        pass

    def forward(self, state, scene):
        return torch.ones(state.shape[0], T, NU)


def reference(seed_batch=2):
    # Single integrator towards the goal at the origin: the reference plan pulls the state back.
    def cost(state, V):
        return (state[:, None, None, :] + 0.1 * V.cumsum(dim=2)).square().sum(dim=(-2, -1))

    planner = ReferencePlanner(MPPI(horizon=T, action_dim=NU, num_samples=256, sigma=0.5, temperature=0.05,
                                    rollout_cost=cost))
    planner.reset(seed_batch, seeds=range(seed_batch))
    return planner


@pytest.mark.parametrize("rho", [0.0, 0.3, 1.0])
def test_the_prior_is_the_lerp_of_reference_and_learned(rho):
    state, scene = torch.ones(2, NU), None
    prior = InterpolatedPrior(reference(), ConstantPrior(), rho)
    expected_reference = reference()(state, scene)
    assert torch.allclose(prior(state, scene), torch.lerp(expected_reference, torch.ones(2, T, NU), rho))


def test_the_reference_carries_its_plan_to_the_next_replan():
    planner, state = reference(), torch.ones(2, NU)
    first = planner(state, None)
    assert torch.all(first.mean(dim=1) < 0)  # heads for the origin
    assert torch.equal(planner.controller.nominal, shift_nominal(first))


def test_rho_outside_zero_one_is_rejected():
    with pytest.raises(ValueError, match="rho must be in"):
        InterpolatedPrior(reference(), ConstantPrior(), 1.5)
