"""A quadratic task cost S(V) = 1/2 (V - U*)^T H (V - U*) on flattened sequences, for theory checks."""
from __future__ import annotations

import torch
from torch import Tensor


def random_spd(d: int, generator: torch.Generator, low: float = 0.5, high: float = 3.0) -> Tensor:
    q, _ = torch.linalg.qr(torch.randn(d, d, generator=generator, dtype=torch.float64))
    eigenvalues = low + (high - low) * torch.rand(d, generator=generator, dtype=torch.float64)
    return q @ torch.diag(eigenvalues) @ q.T


def quadratic_cost(H: Tensor, U_star: Tensor):
    """cost_fn for MPPI.improve: V [B, K, T, nu] -> [B, K]; U_star is flattened [d]."""

    def cost(V: Tensor) -> Tensor:
        delta = V.flatten(start_dim=2) - U_star
        return 0.5 * torch.einsum("bki,ij,bkj->bk", delta, H, delta)

    return cost
