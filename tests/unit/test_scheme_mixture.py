"""Mixture and Mixture-Elite: which half sits where, how many, and which samples enter the mean."""
import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes

B, T, NU = 2, 4, 2
DT = torch.float64


def problem(K, seed=0):
    g = torch.Generator().manual_seed(seed)
    U = torch.randn(B, T, NU, generator=g, dtype=DT)
    U_p = U + 3.0 + torch.randn(B, T, NU, generator=g, dtype=DT)  # far from the nominal: halves never overlap
    noise = torch.randn(B, K, T, NU, generator=g, dtype=DT)
    return U, U_p, noise


SIGMA = torch.tensor([0.1, 0.2], dtype=DT)


@pytest.mark.parametrize("K, at_nominal", [(8, 4), (7, 4), (2, 1)])
@pytest.mark.parametrize("scheme", [schemes.Mixture(), schemes.MixtureElite()], ids=lambda s: type(s).__name__)
def test_first_ceil_half_is_around_the_nominal_and_the_rest_around_the_prior(scheme, K, at_nominal):
    U, U_p, noise = problem(K)
    V = scheme.propose(U, PriorPlan(U_p), noise, SIGMA)
    assert torch.allclose(V[:, :at_nominal], U[:, None] + noise[:, :at_nominal] * SIGMA)
    assert torch.allclose(V[:, at_nominal:], U_p[:, None] + noise[:, at_nominal:] * SIGMA)


def test_mixture_pools_both_halves_in_one_softmax_without_reweighting():
    K, lam = 16, 0.5
    U, U_p, _ = problem(K)
    target = U_p + 0.05  # the cost prefers the prior's neighbourhood

    def cost(V):
        return (V - target[:, None]).square().sum(dim=(-2, -1))

    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.1, temperature=lam, scheme=schemes.Mixture(), dtype=DT)
    U_next, info = ctrl.improve(cost, U, prior=U_p, generator=torch.Generator().manual_seed(1))
    expected = torch.softmax(-info["costs"] / lam, dim=1)
    assert torch.allclose(info["weights"], expected)
    assert torch.allclose(U_next, torch.einsum("bk,bkti->bti", expected, info["samples"]))
    # Every sample that won weight came from the prior half (the nominal half is far from the target).
    assert info["weights"][:, K // 2:].sum(dim=1).min() > 0.999


@pytest.mark.parametrize("K, fraction, elites", [(16, 0.25, 4), (16, 0.5, 8), (10, 0.05, 1)])
def test_mixture_elite_averages_only_its_lowest_cost_elites_with_mppi_weights(K, fraction, elites):
    lam = 0.7
    U, U_p, _ = problem(K)
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.5, temperature=lam,
                scheme=schemes.MixtureElite(elite_fraction=fraction), dtype=DT)
    U_next, info = ctrl.improve(lambda V: V.square().sum(dim=(-2, -1)), U, prior=U_p,
                                generator=torch.Generator().manual_seed(2))
    costs, weights = info["costs"], info["weights"]
    best = costs.argsort(dim=1)[:, :elites]
    assert ((weights > 0).sum(dim=1) == elites).all()
    assert torch.equal((weights > 0).nonzero()[:, 1].view(B, elites).sort(dim=1).values, best.sort(dim=1).values)
    expected = torch.softmax(-costs.gather(1, best) / lam, dim=1)
    assert torch.allclose(weights.gather(1, best), expected)
    assert torch.allclose(U_next, torch.einsum("bk,bkti->bti", weights, info["samples"]))


def test_mixture_elite_never_picks_an_invalid_sample():
    K = 8
    U, U_p, _ = problem(K)

    def cost(V):
        S = V.square().sum(dim=(-2, -1))
        S[:, :3] = float("nan")
        return S

    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.5, temperature=0.5,
                scheme=schemes.MixtureElite(elite_fraction=0.5), dtype=DT)
    U_next, info = ctrl.improve(cost, U, prior=U_p, generator=torch.Generator().manual_seed(3))
    assert (info["weights"][:, :3] == 0).all() and ((info["weights"] > 0).sum(dim=1) == 4).all()
    assert torch.isfinite(U_next).all()


@pytest.mark.parametrize("scheme", [schemes.Mixture(), schemes.MixtureElite()], ids=lambda s: type(s).__name__)
def test_each_update_records_the_weight_its_prior_half_carried(scheme):
    K = 7  # ceil(7/2) = 4 samples at the nominal, 3 at the prior
    U, U_p, _ = problem(K)
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.5, temperature=0.5, scheme=scheme, dtype=DT)
    _, info = ctrl.improve(lambda V: (V - U_p[:, None]).square().sum(dim=(-2, -1)), U, prior=U_p,
                           generator=torch.Generator().manual_seed(4))
    share = scheme.update_statistics()["prior_share"]
    assert share.shape == (B,) and torch.allclose(share, info["weights"][:, 4:].sum(dim=1))
    assert share.min() > 0.999  # the cost's minimum is the prior: its half takes the weight
    scheme.reset()
    assert scheme.update_statistics() == {}
