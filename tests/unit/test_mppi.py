"""MPPI.improve / forward: exactness, batching, gradients, bad input."""
import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes

T, NU, K = 5, 2, 32


def target_cost(target):
    """Distance of every step to a per-problem target [B, nu]."""
    return lambda V: (V - target[:, None, None, :]).square().sum(dim=(-2, -1))


def make(scheme=None, **kwargs):
    kwargs.setdefault("dtype", torch.float64)
    return MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5, scheme=scheme, **kwargs)


def gaussian_log_prob(U_p, scale=0.3):
    return lambda V: -0.5 * ((V - U_p.unsqueeze(1)) / scale).square().sum(dim=(-2, -1))


def all_schemes():
    return [cls() for cls in schemes.SCHEMES.values()]


def prior_for(scheme, U_p):
    return PriorPlan(U_p, gaussian_log_prob(U_p)) if scheme.needs_log_prob else U_p


def test_proxpi_alpha_zero_is_vanilla_exactly():
    target = torch.randn(3, NU, dtype=torch.float64)
    U = torch.randn(3, T, NU, dtype=torch.float64)
    U_p = torch.randn(3, T, NU, dtype=torch.float64)
    vanilla, _ = make(schemes.Vanilla()).improve(target_cost(target), U, generator=torch.Generator().manual_seed(7))
    prox, _ = make(schemes.ProxPI(alpha=0.0)).improve(target_cost(target), U, prior=U_p,
                                                      generator=torch.Generator().manual_seed(7))
    assert torch.equal(vanilla, prox)


@pytest.mark.parametrize("scheme", all_schemes(), ids=lambda s: type(s).__name__)
def test_batch_of_independent_problems_equals_separate_runs(scheme):
    B = 3
    target = torch.randn(B, NU, dtype=torch.float64)
    U = torch.randn(B, T, NU, dtype=torch.float64)
    U_p = torch.randn(B, T, NU, dtype=torch.float64)
    ctrl = make(scheme)
    batched = U
    for _ in range(3):  # several updates, so carried scheme state (GPC-CEM) is covered too
        batched, _ = ctrl.improve(target_cost(target), batched, prior=prior_for(scheme, U_p),
                                  generator=[torch.Generator().manual_seed(100 * b + _) for b in range(B)])
    for b in range(B):
        scheme.reset()
        single = U[b:b + 1]
        for _ in range(3):
            single, _ = ctrl.improve(target_cost(target[b:b + 1]), single, prior=prior_for(scheme, U_p[b:b + 1]),
                                     generator=[torch.Generator().manual_seed(100 * b + _)])
        assert torch.allclose(single[0], batched[b], atol=1e-12)


@pytest.mark.parametrize("scheme", all_schemes(), ids=lambda s: type(s).__name__)
@pytest.mark.parametrize("B", [1, 50])
def test_every_scheme_runs_on_every_device(scheme, B, device):
    ctrl = make(scheme, dtype=torch.float32).to(device)
    target = torch.randn(B, NU, device=device)
    U_p = torch.randn(B, T, NU, device=device)
    U = torch.zeros(B, T, NU, device=device)
    U_next, info = ctrl.improve(target_cost(target), U, prior=prior_for(scheme, U_p),
                                generator=torch.Generator(device=device).manual_seed(0))
    assert U_next.shape == (B, T, NU) and U_next.device.type == device.type
    assert torch.isfinite(U_next).all()
    assert torch.all(info["ess"] >= 1 - 1e-4) and torch.all(info["ess"] <= K + 1e-3)
    assert info["weights"].shape == info["costs"].shape == (B, K)


def test_improve_lowers_the_cost_of_a_simple_problem():
    target = torch.tensor([[1.0, -1.0]], dtype=torch.float64)
    ctrl = make()
    U = torch.zeros(1, T, NU, dtype=torch.float64)
    g = torch.Generator().manual_seed(0)
    start_cost = target_cost(target)(U.unsqueeze(1))
    for _ in range(30):
        U, _ = ctrl.improve(target_cost(target), U, generator=g)
    assert target_cost(target)(U.unsqueeze(1)) < 0.02 * start_cost
    assert torch.allclose(U, target.expand(T, NU), atol=0.25)


def test_gradients_flow_from_update_to_prior_and_match_finite_differences():
    target = torch.randn(2, NU, dtype=torch.float64)
    U = torch.randn(2, T, NU, dtype=torch.float64)
    ctrl = make(schemes.ProxPI(alpha=2.0))

    def update(U_p):
        U_next, _ = ctrl.improve(target_cost(target), U, prior=U_p, generator=torch.Generator().manual_seed(3))
        return U_next

    U_p = torch.randn(2, T, NU, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(update, (U_p,), eps=1e-6, atol=1e-5)
    update(U_p).sum().backward()
    assert U_p.grad.abs().sum() > 0


def test_single_instance_noise_is_constant_over_the_horizon():
    ctrl = make(noise="single_instance")
    _, info = ctrl.improve(target_cost(torch.zeros(1, NU, dtype=torch.float64)),
                           torch.zeros(1, T, NU, dtype=torch.float64), generator=torch.Generator().manual_seed(0))
    V = info["samples"]
    assert torch.equal(V, V[:, :, :1].expand_as(V))
    assert V[:, :, 0].std() > 0.1


def test_action_bounds_clamp_samples_and_update():
    ctrl = make(action_low=-0.1, action_high=[0.2, 0.3])
    far = torch.full((1, NU), 5.0, dtype=torch.float64)
    U, info = ctrl.improve(target_cost(far), torch.zeros(1, T, NU, dtype=torch.float64),
                           generator=torch.Generator().manual_seed(0))
    assert info["samples"][..., 0].max() <= 0.2 and info["samples"][..., 1].max() <= 0.3
    assert info["samples"].min() >= -0.1 and U[..., 1].max() <= 0.3


def test_all_invalid_costs_keep_the_nominal_and_flag_it():
    def cost(V):
        S = V.square().sum(dim=(-2, -1))
        S[0] = float("nan")
        return S

    U = torch.ones(2, T, NU, dtype=torch.float64)
    U_next, info = make().improve(cost, U, generator=torch.Generator().manual_seed(0))
    assert torch.equal(U_next[0], U[0]) and info["all_invalid"].tolist() == [True, False]
    assert torch.isfinite(U_next).all()


def test_nan_prior_never_gives_a_nan_action():
    U_p = torch.full((1, T, NU), float("nan"), dtype=torch.float64)
    for scheme in (schemes.WarmStart(), schemes.ProxPI(1.0), schemes.Blend()):
        U_next, info = make(scheme).improve(target_cost(torch.zeros(1, NU, dtype=torch.float64)),
                                            torch.zeros(1, T, NU, dtype=torch.float64), prior=U_p)
        assert torch.isfinite(U_next).all() and info["all_invalid"].all()


def test_closed_loop_forward_drives_a_point_mass_to_its_target():
    goal = torch.tensor([[1.0, 0.5]], dtype=torch.float64)

    def rollout_cost(position, V):  # single integrator, dt = 0.1
        path = position[:, None, None, :] + 0.1 * V.cumsum(dim=2)
        return 20 * (path - goal[:, None, None, :]).square().sum(dim=(-2, -1)) + 0.1 * V.square().sum(dim=(-2, -1))

    ctrl = make(rollout_cost=rollout_cost)
    ctrl.reset(1, seeds=[0])
    position = torch.zeros(1, NU, dtype=torch.float64)
    for _ in range(60):
        u, info = ctrl(position)
        position = position + 0.1 * u
    assert torch.linalg.norm(position - goal) < 0.1
    assert ctrl.nominal.shape == (1, T, NU)


def test_closed_loop_with_seeds_is_reproducible():
    def rollout_cost(state, V):
        return V.square().sum(dim=(-2, -1))

    actions = []
    for _ in range(2):
        ctrl = make(rollout_cost=rollout_cost)
        ctrl.reset(2, seeds=[4, 5])
        actions.append(ctrl(torch.zeros(2, NU, dtype=torch.float64))[0])
    assert torch.equal(*actions)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"temperature": 0.0}, "temperature"), ({"temperature": -1.0}, "temperature"),
    ({"num_samples": 0}, "num_samples"), ({"sigma": [0.1, 0.2, 0.3]}, "sigma"),
    ({"sigma": -0.1}, "sigma"), ({"noise": "pink"}, "noise"),
])
def test_bad_construction_is_rejected(kwargs, fragment):
    args = dict(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5)
    args.update(kwargs)
    with pytest.raises(ValueError, match=fragment):
        MPPI(**args)


def test_negative_alpha_is_rejected():
    with pytest.raises(ValueError, match="alpha"):
        schemes.ProxPI(alpha=-0.1)


@pytest.mark.parametrize("bad, fragment", [
    (torch.zeros(2, T + 1, NU, dtype=torch.float64), r"prior has shape \[2, 6, 2\], expected \[2, 5, 2\]"),
    (torch.zeros(2, T, NU, dtype=torch.float32), "prior has dtype torch.float32"),
    (None, "pass prior"),
])
def test_bad_prior_names_expected_and_actual(bad, fragment):
    with pytest.raises(ValueError, match=fragment):
        make(schemes.ProxPI(1.0)).improve(lambda V: V.sum(dim=(-2, -1)), torch.zeros(2, T, NU, dtype=torch.float64),
                                          prior=bad)


def test_bad_nominal_and_cost_shape_are_rejected():
    ctrl = make()
    with pytest.raises(ValueError, match=r"nominal has shape \[2, 5\], expected \[B, 5, 2\]"):
        ctrl.improve(lambda V: V.sum(dim=(-2, -1)), torch.zeros(2, T, dtype=torch.float64))
    with pytest.raises(ValueError, match=r"cost_fn returned \(2, 32, 5\)"):
        ctrl.improve(lambda V: V.sum(dim=-1), torch.zeros(2, T, NU, dtype=torch.float64))


def test_residual_mppi_requires_a_log_prob():
    with pytest.raises(ValueError, match="log_prob"):
        make(schemes.ResidualMPPI()).improve(lambda V: V.sum(dim=(-2, -1)), torch.zeros(1, T, NU, dtype=torch.float64),
                                             prior=torch.zeros(1, T, NU, dtype=torch.float64))


def test_buffers_follow_the_default_dtype():
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    try:
        ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5, action_low=-1.0,
                    action_high=1.0)
        ctrl.reset(2)
    finally:
        torch.set_default_dtype(previous)
    assert ctrl.sigma.dtype == ctrl.action_low.dtype == ctrl.nominal.dtype == torch.float64
    assert MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5).sigma.dtype == previous


@pytest.mark.parametrize("convert", [lambda c: c.double(), lambda c: c.to(torch.float64)], ids=["double", "to"])
@pytest.mark.parametrize("scheme", all_schemes(), ids=lambda s: type(s).__name__)
def test_a_float32_controller_converted_to_float64_runs_in_float64(convert, scheme):
    ctrl = make(scheme, dtype=torch.float32, action_low=-2.0, action_high=2.0)
    U32 = torch.zeros(2, T, NU)
    ctrl.improve(target_cost(torch.ones(2, NU)), U32, prior=prior_for(scheme, torch.ones(2, T, NU)))
    convert(ctrl)
    assert ctrl.sigma.dtype == ctrl.action_low.dtype == torch.float64
    U = torch.zeros(2, T, NU, dtype=torch.float64)
    U_next, info = ctrl.improve(target_cost(torch.ones(2, NU, dtype=torch.float64)), U,
                                prior=prior_for(scheme, torch.ones(2, T, NU, dtype=torch.float64)))
    assert U_next.dtype == info["samples"].dtype == torch.float64
    with pytest.raises(ValueError, match="expected torch.float64"):
        ctrl.improve(target_cost(torch.ones(2, NU)), U32, prior=prior_for(scheme, torch.ones(2, T, NU)))


def test_non_float_dtype_is_rejected():
    with pytest.raises(ValueError, match="floating-point"):
        make(dtype=torch.int64)


def test_all_invalid_problem_gives_zero_not_nan_gradients_to_the_prior():
    def cost(V):
        S = V.square().sum(dim=(-2, -1))
        return torch.where(torch.arange(2)[:, None] == 0, float("nan"), S)  # every sample of problem 0 invalid

    U_p = torch.randn(2, T, NU, dtype=torch.float64, requires_grad=True)
    U_next, info = make(schemes.ProxPI(alpha=2.0)).improve(cost, torch.zeros(2, T, NU, dtype=torch.float64),
                                                           prior=U_p, generator=torch.Generator().manual_seed(0))
    U_next.square().sum().backward()
    assert info["all_invalid"].tolist() == [True, False]
    assert torch.isfinite(U_p.grad).all()
    assert (U_p.grad[0] == 0).all() and U_p.grad[1].abs().sum() > 0


def test_fine_tuning_a_prior_through_proxpi_survives_all_invalid_replans():
    """A learning loop: the prior is a network, the loss is the task cost of ProxPI's update."""
    torch.manual_seed(0)
    prior = torch.nn.Linear(NU, T * NU).double()
    ctrl = make(schemes.ProxPI(alpha=1.0))
    observation = torch.randn(3, NU, dtype=torch.float64)
    g = torch.Generator().manual_seed(1)
    for step in range(6):
        def cost(V):  # on even steps the model rejects every rollout of problem 1 (a simulator blow-up)
            S = V.square().sum(dim=(-2, -1))
            return S.masked_fill((torch.arange(3)[:, None] == 1) & (step % 2 == 0), float("nan"))

        U_next, _ = ctrl.improve(cost, torch.zeros(3, T, NU, dtype=torch.float64),
                                 prior=prior(observation).view(3, T, NU), generator=g)
        prior.zero_grad()
        U_next.square().sum().backward()
        assert all(torch.isfinite(p.grad).all() for p in prior.parameters())
        with torch.no_grad():  # plain SGD (torch.optim's first import costs seconds)
            for p in prior.parameters():
                p -= 1e-2 * p.grad
    assert all(torch.isfinite(p).all() for p in prior.parameters())
