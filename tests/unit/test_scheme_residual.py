"""Residual-MPPI: prior-centred samples scored by the (residual) cost minus scale * log pi(V)."""
import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes

B, T, NU, K = 2, 4, 2, 16
DT = torch.float64


def gaussian_log_prob(U_p, scale=0.3):
    return lambda V: -0.5 * ((V - U_p.unsqueeze(1)) / scale).square().sum(dim=(-2, -1))


def prior_plan(seed=0):
    U_p = torch.randn(B, T, NU, generator=torch.Generator().manual_seed(seed), dtype=DT)
    return PriorPlan(U_p, gaussian_log_prob(U_p))


def test_the_runner_must_score_it_with_the_residual_cost_and_hand_it_a_likelihood():
    scheme = schemes.ResidualMPPI()
    assert scheme.uses_residual_cost is True and scheme.needs_log_prob is True and scheme.uses_prior is True
    assert not any(cls().uses_residual_cost for name, cls in schemes.SCHEMES.items() if name != "residual_mppi")


@pytest.mark.parametrize("scale", [1.0, 2.5])
def test_objective_subtracts_the_scaled_prior_log_likelihood_and_weights_follow_it(scale):
    lam = 0.4
    plan = prior_plan()
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=lam,
                scheme=schemes.ResidualMPPI(scale=scale), dtype=DT)
    residual = lambda V: (V[..., 0] - 1.0).square().sum(dim=-1)  # only the new requirement
    U_next, info = ctrl.improve(residual, torch.zeros(B, T, NU, dtype=DT), prior=plan,
                                generator=torch.Generator().manual_seed(1))
    V = info["samples"]
    assert torch.allclose(info["objective"], residual(V) - scale * plan.log_prob(V))
    assert torch.allclose(info["weights"], torch.softmax(-(residual(V) - scale * plan.log_prob(V)) / lam, dim=1))
    assert torch.allclose(U_next, torch.einsum("bk,bkti->bti", info["weights"], V))


def test_with_no_residual_cost_the_likelihood_alone_picks_the_samples_nearest_the_prior():
    plan = prior_plan(2)
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.1, scheme=schemes.ResidualMPPI(),
                dtype=DT)
    _, info = ctrl.improve(lambda V: torch.zeros(V.shape[:2], dtype=DT), torch.zeros(B, T, NU, dtype=DT),
                           prior=plan, generator=torch.Generator().manual_seed(3))
    nearest = (info["samples"] - plan.actions[:, None]).square().sum(dim=(-2, -1)).argmin(dim=1)
    assert torch.equal(info["weights"].argmax(dim=1), nearest)
    assert info["ess"].max() < K / 2  # a flat objective would give ESS = K


def test_samples_are_centred_on_the_prior_not_the_nominal():
    plan = prior_plan(4)
    g = torch.Generator().manual_seed(5)
    noise = torch.randn(B, K, T, NU, generator=g, dtype=DT)
    sigma = torch.tensor([0.1, 0.2], dtype=DT)
    V = schemes.ResidualMPPI().propose(torch.full((B, T, NU), 9.0, dtype=DT), plan, noise, sigma)
    assert torch.allclose(V, plan.actions[:, None] + noise * sigma)


def test_a_log_prob_of_the_wrong_shape_is_rejected():
    U_p = torch.zeros(B, T, NU, dtype=DT)
    plan = PriorPlan(U_p, lambda V: torch.zeros(B, dtype=DT))
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.1, scheme=schemes.ResidualMPPI(),
                dtype=DT)
    with pytest.raises(ValueError, match=r"log_prob returned shape \(2,\), expected \(2, 16\)"):
        ctrl.improve(lambda V: V.sum(dim=(-2, -1)), U_p, prior=plan)
