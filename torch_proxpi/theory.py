"""The local Gaussian model of Sec. III.

Around a local minimiser U* the ProxPI objective is S'(V) = 1/2 ||V - U*||_H^2 + alpha ||V - U_p||^2
(eq. 13). With the proposal q = N(U_bar, Sigma), the Gibbs target is N(m_alpha(U_bar), C_alpha).

Everything works on flattened sequences: vectors [d], matrices [d, d], d = T * nu.
"""
from __future__ import annotations

import torch
from torch import Tensor


def _identity_like(H: Tensor) -> Tensor:
    return torch.eye(H.shape[-1], dtype=H.dtype, device=H.device)


def local_covariance(H: Tensor, Sigma: Tensor, lam: float, alpha: float) -> Tensor:
    """C_alpha = [Sigma^-1 + (H + 2 alpha I) / lambda]^-1 (eq. 15)."""
    precision = torch.linalg.inv(Sigma) + (H + 2.0 * alpha * _identity_like(H)) / lam
    return torch.linalg.inv(precision)


def local_target(H: Tensor, U_star: Tensor, U_p: Tensor, Sigma: Tensor, lam: float, alpha: float,
                 U_bar: Tensor) -> tuple[Tensor, Tensor]:
    """(m_alpha(U_bar), C_alpha) of eqs. 15-16: the infinite-sample limit of one MPPI update."""
    C = local_covariance(H, Sigma, lam, alpha)
    information = torch.linalg.solve(Sigma, U_bar) + (H @ U_star + 2.0 * alpha * U_p) / lam
    return C @ information, C


def fixed_point(H: Tensor, U_star: Tensor, U_p: Tensor, alpha: float) -> Tensor:
    """U_dagger = (H + 2 alpha I)^-1 (H U* + 2 alpha U_p) (eq. 17)."""
    return torch.linalg.solve(H + 2.0 * alpha * _identity_like(H), H @ U_star + 2.0 * alpha * U_p)


def contraction_matrix(H: Tensor, Sigma: Tensor, lam: float, alpha: float) -> Tensor:
    """A_alpha = C_alpha Sigma^-1: U_{j+1} - U_dagger = A_alpha (U_j - U_dagger) (eq. 18)."""
    return local_covariance(H, Sigma, lam, alpha) @ torch.linalg.inv(Sigma)


def spectral_radius(A: Tensor) -> float:
    return torch.linalg.eigvals(A).abs().max().item()


def mean_displacement(H: Tensor, U_star: Tensor, U_p: Tensor, Sigma: Tensor, lam: float, alpha: float,
                      U_bar: Tensor) -> Tensor:
    """g_alpha = m_alpha(U_bar) - U_bar = C_alpha / lambda [H (U* - U_bar) + 2 alpha (U_p - U_bar)] (eq. 21)."""
    C = local_covariance(H, Sigma, lam, alpha)
    return C @ (H @ (U_star - U_bar) + 2.0 * alpha * (U_p - U_bar)) / lam


def chi2(m: Tensor, C: Tensor, U_bar: Tensor, Sigma: Tensor) -> float:
    """chi^2(N(m, C) || N(U_bar, Sigma)) of eq. 20; finite whenever 2 Sigma - C is positive definite.

    chi^2 + 1 = |Sigma| / sqrt(|C| |2 Sigma - C|) exp[g^T (2 Sigma - C)^-1 g], g = m - U_bar.
    """
    wide = 2.0 * Sigma - C
    g = m - U_bar
    log_ratio = (torch.linalg.slogdet(Sigma).logabsdet
                 - 0.5 * (torch.linalg.slogdet(C).logabsdet + torch.linalg.slogdet(wide).logabsdet)
                 + g @ torch.linalg.solve(wide, g))
    return torch.expm1(log_ratio).item()


def alpha_factors(h: Tensor, r: float, lam: float, alpha: float) -> tuple[Tensor, Tensor]:
    """(a_i, b_i) of eq. 23 for Sigma = r^2 I and curvatures h_i (eigenvalues of H).

    a_i: fraction of the distance to U_dagger that survives one update;
    b_i: fraction of the prior displacement U_p - U* that remains at U_dagger.
    """
    a = lam / (lam + r**2 * (h + 2.0 * alpha))
    b = 2.0 * alpha / (h + 2.0 * alpha)
    return a, b
