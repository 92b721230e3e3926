"""AdaptiveProxPI: the weight rule, its guarantee in the local model (eqs. 22-23), exactness and gradients."""
import pytest
import torch
from hydra import compose, initialize_config_module
from hydra.utils import instantiate

from torch_proxpi import MPPI, PriorPlan, schemes, theory
from torch_proxpi.app.build import build_scheme
from torch_proxpi.app.settings import ControllerSettings
from torch_proxpi.schemes.adaptive import AdaptiveProxPI
from .quadratic import random_spd

T, NU, K = 4, 2, 64


def make(scheme):
    return MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5, scheme=scheme, dtype=torch.float64)


def target_cost(target):
    return lambda V: (V - target[:, None, None, :]).square().sum(dim=(-2, -1))


def test_the_weight_is_the_base_weight_near_the_nominal_and_shrinks_as_one_over_distance_squared():
    scheme = AdaptiveProxPI(alpha=5.0, tolerance=0.2)
    nominal = torch.zeros(3, T, NU, dtype=torch.float64)
    prior = torch.zeros(3, T, NU, dtype=torch.float64)
    prior[1] += 0.1  # ||d||^2 = 0.08: 4 * 0.2 / 0.08 = 10 > 5, the base weight
    prior[2] += 1.0  # ||d||^2 = 8: 4 * 0.2 / 8 = 0.1
    make(scheme).improve(target_cost(torch.zeros(3, NU, dtype=torch.float64)), nominal, prior=prior,
                         generator=torch.Generator().manual_seed(0))
    assert torch.allclose(scheme.last_alpha, torch.tensor([5.0, 5.0, 0.1], dtype=torch.float64))


def test_with_the_cap_inactive_it_is_proxpi_exactly():
    target = torch.randn(2, NU, dtype=torch.float64)
    nominal = torch.randn(2, T, NU, dtype=torch.float64)
    prior = nominal + 0.01 * torch.randn(2, T, NU, dtype=torch.float64)
    fixed, _ = make(schemes.ProxPI(alpha=2.0)).improve(target_cost(target), nominal, prior=prior,
                                                       generator=torch.Generator().manual_seed(3))
    adaptive, _ = make(AdaptiveProxPI(alpha=2.0, tolerance=1.0)).improve(target_cost(target), nominal, prior=prior,
                                                                         generator=torch.Generator().manual_seed(3))
    assert torch.equal(fixed, adaptive)


def test_alpha_zero_is_vanilla_exactly():
    target = torch.randn(2, NU, dtype=torch.float64)
    nominal = torch.randn(2, T, NU, dtype=torch.float64)
    vanilla, _ = make(schemes.Vanilla()).improve(target_cost(target), nominal, generator=torch.Generator().manual_seed(1))
    adaptive, _ = make(AdaptiveProxPI(alpha=0.0)).improve(target_cost(target), nominal,
                                                          prior=torch.randn(2, T, NU, dtype=torch.float64),
                                                          generator=torch.Generator().manual_seed(1))
    assert torch.equal(vanilla, adaptive)


def test_gradients_reach_the_prior_through_the_proximal_term_at_the_chosen_weight():
    target = torch.randn(1, NU, dtype=torch.float64)
    nominal = torch.zeros(1, T, NU, dtype=torch.float64)
    prior = torch.full((1, T, NU), 0.8, dtype=torch.float64, requires_grad=True)
    adaptive = AdaptiveProxPI(alpha=50.0, tolerance=0.5)
    U, _ = make(adaptive).improve(target_cost(target), nominal, prior=prior, generator=torch.Generator().manual_seed(2))
    (grad_adaptive,) = torch.autograd.grad(U.sum(), prior)
    chosen = float(adaptive.last_alpha)
    assert chosen < 50.0  # the cap binds here
    U_fixed, _ = make(schemes.ProxPI(alpha=chosen)).improve(target_cost(target), nominal, prior=prior,
                                                           generator=torch.Generator().manual_seed(2))
    (grad_fixed,) = torch.autograd.grad(U_fixed.sum(), prior)
    assert grad_adaptive.abs().sum() > 0 and torch.allclose(grad_adaptive, grad_fixed)


@pytest.mark.parametrize("seed", range(5))
def test_in_the_local_model_the_fixed_point_excess_stays_within_the_tolerance(seed):
    """S(U_dagger) - S(U*) <= alpha ||U_p - U*||^2 / 4 for every H >= 0 (eqs. 22-23), so the rule's weight,
    measured at U* itself, keeps the excess below the tolerance for any base weight."""
    g = torch.Generator().manual_seed(seed)
    d, tolerance = 8, 0.1
    H = random_spd(d, g, low=0.01, high=50.0)
    U_star = torch.randn(d, generator=g, dtype=torch.float64)
    U_p = U_star + 2.0 * torch.randn(d, generator=g, dtype=torch.float64)
    scheme = AdaptiveProxPI(alpha=1e4, tolerance=tolerance)
    scheme.propose(U_star.view(1, d, 1), None, torch.zeros(1, 1, d, 1, dtype=torch.float64), torch.ones(1))
    alpha = float(scheme.weight(U_p.view(1, d, 1)))
    U_dagger = theory.fixed_point(H, U_star, U_p, alpha)
    excess = 0.5 * (U_dagger - U_star) @ H @ (U_dagger - U_star)
    assert alpha < 1e4 and excess <= tolerance * (1 + 1e-9)
    # ... while the base weight alone would leave the fixed point near the mismatched prior.
    U_base = theory.fixed_point(H, U_star, U_p, 1e4)
    assert 0.5 * (U_base - U_star) @ H @ (U_base - U_star) > 10 * tolerance


def test_state_is_per_update_and_reset_forgets_it():
    scheme = AdaptiveProxPI(alpha=1.0)
    with pytest.raises(ValueError, match="call propose before objective"):
        scheme.objective(torch.zeros(1, K), torch.zeros(1, K, T, NU), PriorPlan(torch.zeros(1, T, NU)))
    make(scheme).improve(target_cost(torch.zeros(1, NU, dtype=torch.float64)), torch.zeros(1, T, NU, dtype=torch.float64),
                         prior=torch.ones(1, T, NU, dtype=torch.float64))
    assert scheme.last_alpha is not None
    scheme.reset()
    assert scheme.last_alpha is None


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="alpha"):
        AdaptiveProxPI(alpha=-1.0)
    with pytest.raises(ValueError, match="tolerance"):
        AdaptiveProxPI(alpha=1.0, tolerance=0.0)


def test_the_config_registers_it_with_the_task_alpha_and_the_run_temperature_as_tolerance():
    for lam, expected in (([], None), (["controller.lam={default: 10.0, proxpi_adaptive: 2.0}"], 2.0)):
        with initialize_config_module("torch_proxpi.conf", version_base="1.3"):
            cfg = compose("config", overrides=["task=reach2d", "scheme=proxpi_adaptive", *lam])
        settings = ControllerSettings.resolve(cfg, instantiate(cfg.task, _convert_="all"), "proxpi_adaptive")
        scheme = build_scheme(cfg.scheme, settings)
        assert isinstance(scheme, schemes.SCHEMES["proxpi_adaptive"])
        assert scheme.alpha == cfg.task.controller_defaults.alpha
        assert scheme.tolerance == settings.lam == (expected or cfg.controller.lam)
