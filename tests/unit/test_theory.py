"""The local Gaussian model of Sec. III against Monte-Carlo and against MPPI itself."""
import pytest
import torch

from torch_proxpi import MPPI, schemes, theory

from .quadratic import quadratic_cost, random_spd

T, NU = 3, 2
D = T * NU


def problem(seed: int, sigma: float = 0.5):
    g = torch.Generator().manual_seed(seed)
    H = random_spd(D, g)
    U_star = torch.randn(D, generator=g, dtype=torch.float64)
    U_p = U_star + 0.5 * torch.randn(D, generator=g, dtype=torch.float64)
    Sigma = sigma**2 * torch.eye(D, dtype=torch.float64)
    return H, U_star, U_p, Sigma


def controller(scheme, num_samples: int, sigma: float = 0.5, lam: float = 1.0) -> MPPI:
    return MPPI(horizon=T, action_dim=NU, num_samples=num_samples, sigma=sigma, temperature=lam,
                scheme=scheme, dtype=torch.float64)


def standard_error(m, C, U_bar, Sigma, K):
    # Self-normalised IS: Var[estimate] ~ diag(C) (1 + chi^2) / K.
    return torch.sqrt(torch.diagonal(C) * (1.0 + theory.chi2(m, C, U_bar, Sigma)) / K)


@pytest.mark.parametrize("scheme, centre", [
    (schemes.Vanilla(), "nominal"), (schemes.ProxPI(alpha=0.7), "nominal"), (schemes.WarmStart(), "prior")])
def test_improve_matches_local_target_mean(scheme, centre):
    H, U_star, U_p, Sigma = problem(0)
    alpha = getattr(scheme, "alpha", 0.0)
    nominal = torch.randn(D, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
    U_bar = nominal if centre == "nominal" else U_p
    K = 200_000
    ctrl = controller(scheme, K)
    U_next, info = ctrl.improve(quadratic_cost(H, U_star), nominal.view(1, T, NU), prior=U_p.view(1, T, NU),
                                generator=torch.Generator().manual_seed(2))
    m, C = theory.local_target(H, U_star, U_p, Sigma, 1.0, alpha, U_bar)
    error = (U_next.flatten() - m).abs()
    assert torch.all(error < 5 * standard_error(m, C, U_bar, Sigma, K) + 1e-3), error


def test_proxpi_converges_to_fixed_point_at_spectral_rate():
    H, U_star, U_p, Sigma = problem(3)
    alpha, lam, K = 0.5, 1.0, 100_000
    A = theory.contraction_matrix(H, Sigma, lam, alpha)
    rho = theory.spectral_radius(A)
    assert 0.0 < rho < 1.0
    U_dagger = theory.fixed_point(H, U_star, U_p, alpha)
    ctrl = controller(schemes.ProxPI(alpha), K, lam=lam)
    g = torch.Generator().manual_seed(4)
    U = (U_star - 0.5).view(1, T, NU)
    predicted = U.flatten() - U_dagger
    for _ in range(6):
        U, _ = ctrl.improve(quadratic_cost(H, U_star), U, prior=U_p.view(1, T, NU), generator=g)
        predicted = A @ predicted
        assert torch.allclose(U.flatten() - U_dagger, predicted, atol=0.02)
    # Geometric: the error norm shrinks at least as fast as rho^j (A is symmetric-similar, so ||A^j|| <= rho^j * cond).
    start = torch.linalg.norm(U_star - 0.5 - U_dagger)
    assert torch.linalg.norm(U.flatten() - U_dagger) < 1.5 * rho**6 * start + 0.02


def test_warm_start_resets_to_m0_of_prior_whatever_came_before():
    H, U_star, U_p, Sigma = problem(5)
    m0, C0 = theory.local_target(H, U_star, U_p, Sigma, 1.0, 0.0, U_p)
    K = 200_000
    ctrl = controller(schemes.WarmStart(), K)
    tolerance = 5 * standard_error(m0, C0, U_p, Sigma, K) + 1e-3
    for seed, start in enumerate([U_star, U_p + 3.0, -U_p]):
        U_next, _ = ctrl.improve(quadratic_cost(H, U_star), start.view(1, T, NU), prior=U_p.view(1, T, NU),
                                 generator=torch.Generator().manual_seed(seed))
        assert torch.all((U_next.flatten() - m0).abs() < tolerance)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_chi2_matches_monte_carlo_weight_variance(seed):
    g = torch.Generator().manual_seed(10 + seed)
    d = 2
    H = random_spd(d, g, 0.5, 1.5)
    U_star = 0.5 * torch.randn(d, generator=g, dtype=torch.float64)
    U_p = U_star + 0.5 * torch.randn(d, generator=g, dtype=torch.float64)
    alpha = float(torch.rand(1, generator=g)) * 0.5
    lam, r = 1.0, 0.6
    Sigma = r**2 * torch.eye(d, dtype=torch.float64)
    U_bar = U_star + 0.3 * torch.randn(d, generator=g, dtype=torch.float64)
    m, C = theory.local_target(H, U_star, U_p, Sigma, lam, alpha, U_bar)

    V = U_bar + r * torch.randn(2_000_000, d, generator=g, dtype=torch.float64)
    S_prime = 0.5 * ((V - U_star) @ H * (V - U_star)).sum(-1) + alpha * (V - U_p).square().sum(-1)
    w = torch.exp(-(S_prime - S_prime.min()) / lam)
    monte_carlo = (w.var() / w.mean() ** 2).item()
    assert theory.chi2(m, C, U_bar, Sigma) == pytest.approx(monte_carlo, rel=0.05)


def test_g_alpha_is_the_mean_step_and_vanishes_at_the_fixed_point():
    H, U_star, U_p, Sigma = problem(6)
    alpha, lam = 0.8, 0.5
    U_bar = U_star + 1.0
    m, _ = theory.local_target(H, U_star, U_p, Sigma, lam, alpha, U_bar)
    assert torch.allclose(theory.mean_displacement(H, U_star, U_p, Sigma, lam, alpha, U_bar), m - U_bar)
    U_dagger = theory.fixed_point(H, U_star, U_p, alpha)
    g_at_fixed = theory.mean_displacement(H, U_star, U_p, Sigma, lam, alpha, U_dagger)
    assert torch.allclose(g_at_fixed, torch.zeros(D, dtype=torch.float64), atol=1e-12)


def test_alpha_factors_are_eigenvalues_of_A_and_the_bias_coefficient():
    h = torch.tensor([0.1, 0.5, 2.0, 10.0], dtype=torch.float64)
    H, r, lam, alpha = torch.diag(h), 0.3, 0.2, 0.7
    a, b = theory.alpha_factors(h, r, lam, alpha)
    A = theory.contraction_matrix(H, r**2 * torch.eye(4, dtype=torch.float64), lam, alpha)
    assert torch.allclose(torch.diagonal(A), a)
    U_star, U_p = torch.zeros(4, dtype=torch.float64), torch.ones(4, dtype=torch.float64)
    assert torch.allclose(theory.fixed_point(H, U_star, U_p, alpha) - U_star, b * (U_p - U_star))
    # More alpha: faster contraction, more bias (Sec. III-D).
    a2, b2 = theory.alpha_factors(h, r, lam, 2 * alpha)
    assert torch.all(a2 < a) and torch.all(b2 > b)
