"""GPC-CEM: its candidate pool, the candidate it executes, and a spread that follows the elites."""
import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes

B, T, NU, K = 2, 5, 2, 20
DT = torch.float64
SIGMA = 0.2


def make(**kwargs):
    return MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=SIGMA, temperature=0.5,
                scheme=schemes.GPCCEM(**kwargs), dtype=DT)


def problem(seed=0):
    g = torch.Generator().manual_seed(seed)
    U = torch.randn(B, T, NU, generator=g, dtype=DT)
    return U, U + 2.0, torch.randn(B, NU, generator=g, dtype=DT)


def to_target(target):
    return lambda V: (V - target[:, None, None, :]).square().sum(dim=(-2, -1))


def near_either(U, U_p):
    """Low cost near the nominal and near the prior alike, so the elites come from both centres."""
    def cost(V):
        return torch.minimum((V - U[:, None]).square().sum(dim=(-2, -1)), (V - U_p[:, None]).square().sum(dim=(-2, -1)))
    return cost


def elite_std(samples, costs, elites):
    index = costs.argsort(dim=1)[:, :elites]
    chosen = samples.gather(1, index[:, :, None, None].expand(-1, -1, T, NU))
    return chosen.std(dim=1, unbiased=False)


def test_executes_and_carries_its_lowest_cost_candidate_with_one_hot_weights():
    U, U_p, target = problem()
    U_next, info = make().improve(to_target(target), U, prior=U_p, generator=torch.Generator().manual_seed(1))
    best = info["costs"].argmin(dim=1)
    assert torch.equal(U_next, info["samples"][torch.arange(B), best])
    assert torch.equal(info["weights"], torch.nn.functional.one_hot(best, K).to(DT))
    assert torch.equal(info["ess"], torch.ones(B, dtype=DT))
    assert schemes.GPCCEM.forms_softmax_weights is False and schemes.Mixture.forms_softmax_weights is True


def test_pool_is_the_nominal_then_cem_samples_then_prior_samples_at_base_sigma():
    U, U_p, _ = problem(2)
    scheme = schemes.GPCCEM()
    noise = torch.randn(B, K, T, NU, generator=torch.Generator().manual_seed(3), dtype=DT)
    sigma = torch.tensor([0.1, 0.3], dtype=DT)
    scheme.spread = torch.full((B, T, NU), 0.7, dtype=DT)  # a spread carried from an earlier update
    V = scheme.propose(U, PriorPlan(U_p), noise, sigma)
    half = K // 2
    assert torch.equal(V[:, 0], U)
    assert torch.allclose(V[:, 1:half], U[:, None] + noise[:, 1:half] * 0.7)
    assert torch.allclose(V[:, half:], U_p[:, None] + noise[:, half:] * sigma)


def test_the_carried_plan_never_gets_worse_within_an_update():
    U, U_p, target = problem(4)
    ctrl, cost = make(), to_target(target)
    g = torch.Generator().manual_seed(5)
    for _ in range(10):
        U_next, _ = ctrl.improve(cost, U, prior=U_p, generator=g)
        assert (cost(U_next[:, None]) <= cost(U[:, None])).all()
        U = U_next


def test_spread_grows_to_the_std_of_elites_that_disagree():
    U, U_p, _ = problem(6)
    ctrl = make(elite_fraction=0.2)

    _, info = ctrl.improve(near_either(U, U_p), U, prior=U_p, generator=torch.Generator().manual_seed(7))
    elites = info["costs"].argsort(dim=1)[:, :4]
    assert ((elites < K // 2).any(dim=1) & (elites >= K // 2).any(dim=1)).all()  # elites from both centres
    expected = elite_std(info["samples"], info["costs"], elites=4).clamp(min=SIGMA)
    assert torch.allclose(ctrl.scheme.spread, expected)
    assert ctrl.scheme.spread.mean() > 2 * SIGMA


def test_spread_contracts_onto_agreeing_elites_down_to_its_floor_and_shapes_the_next_pool():
    U, U_p, _ = problem(8)
    ctrl = make(elite_fraction=0.2, min_std_fraction=0.25)
    g = torch.Generator().manual_seed(9)
    cost = to_target(U[:, 0])  # the nominal's own neighbourhood is best
    spreads = []
    for _ in range(4):
        _, info = ctrl.improve(cost, U, prior=U_p, generator=g)
        spreads.append(ctrl.scheme.spread.clone())
    assert spreads[-1].mean() < 0.6 * SIGMA and (spreads[-1] >= 0.25 * SIGMA - 1e-12).all()
    assert torch.allclose(spreads[-1], elite_std(info["samples"], info["costs"], 4).clamp(min=0.25 * SIGMA))

    noise = torch.randn(B, K, T, NU, generator=g, dtype=DT)
    V = ctrl.scheme.propose(U, PriorPlan(U_p), noise, ctrl.sigma)
    assert torch.allclose(V[:, 1:K // 2], U[:, None] + noise[:, 1:K // 2] * spreads[-1][:, None])


def test_spread_cap_and_reset():
    U, U_p, _ = problem(10)
    ctrl = make(elite_fraction=0.2, max_std_fraction=1.5)
    ctrl.improve(near_either(U, U_p), U, prior=U_p, generator=torch.Generator().manual_seed(11))
    assert torch.isclose(ctrl.scheme.spread.max(), torch.tensor(1.5 * SIGMA, dtype=DT))
    ctrl.reset(B)
    assert ctrl.scheme.spread is None


def test_all_invalid_problem_keeps_its_nominal_and_its_spread():
    U, U_p, target = problem(12)
    ctrl = make(elite_fraction=0.2, min_std_fraction=0.25)
    g = torch.Generator().manual_seed(13)
    ctrl.improve(to_target(target), U, prior=U_p, generator=g)
    before = ctrl.scheme.spread.clone()

    def cost(V):
        S = to_target(target)(V)
        S[0] = float("nan")
        return S

    U_next, info = ctrl.improve(cost, U, prior=U_p, generator=g)
    assert torch.equal(U_next[0], U[0]) and info["all_invalid"].tolist() == [True, False]
    assert torch.equal(ctrl.scheme.spread[0], before[0]) and not torch.equal(ctrl.scheme.spread[1], before[1])


def test_spread_follows_the_controller_to_another_dtype():
    U, U_p, target = problem(14)
    ctrl = make()
    ctrl.improve(to_target(target), U, prior=U_p, generator=torch.Generator().manual_seed(15))
    ctrl.float()
    assert ctrl.scheme.spread.dtype == torch.float32 and ctrl.scheme.base_sigma.dtype == torch.float32
    U_next, _ = ctrl.improve(to_target(target.float()), U.float(), prior=U_p.float())
    assert U_next.dtype == torch.float32


def test_spread_follows_the_controller_to_its_device(device):
    U, U_p, target = problem(16)
    ctrl = make()
    ctrl.improve(to_target(target), U, prior=U_p, generator=torch.Generator().manual_seed(17))
    ctrl.to(device)
    assert ctrl.scheme.spread.device.type == ctrl.scheme.base_sigma.device.type == device.type
    U_next, _ = ctrl.improve(to_target(target.to(device)), U.to(device), prior=U_p.to(device),
                             generator=torch.Generator(device=device).manual_seed(18))
    assert U_next.device.type == device.type and ctrl.scheme.spread.device.type == device.type


@pytest.mark.parametrize("kwargs, fragment", [
    ({"elite_fraction": 0.0}, "elite_fraction"), ({"min_std_fraction": 0.0}, "min_std_fraction"),
    ({"min_std_fraction": 1.0, "max_std_fraction": 0.5}, "max_std_fraction"),
])
def test_bad_settings_are_rejected(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        schemes.GPCCEM(**kwargs)
