"""SB3's SAC actor in plain torch: MLP -> (mu, log_std) -> tanh squash -> action bounds.

Inference and log-likelihoods need no stable-baselines3 and stay differentiable.
"""
from __future__ import annotations

import math
from typing import Sequence

import torch
from torch import Tensor, nn

# SB3 caps log_std to these values (stable_baselines3/sac/policies.py).
LOG_STD_MIN = -20.0
LOG_STD_MAX = 2.0
# atanh(1 - 1e-6) ~ 7.25: keeps log_prob finite for actions on or beyond the bounds.
SQUASH_EDGE = 1e-6

ACTIVATIONS: dict[str, type[nn.Module]] = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}


class TanhGaussianActor(nn.Module):
    """pi(u | obs): u = center + half_range * tanh(z), z ~ N(mu(obs), exp(log_std(obs))^2).

    Module names (latent_pi, mu, log_std) match SB3's ``Actor`` so its weights copy over.
    """

    def __init__(
        self,
        obs_dim: int,
        action_low: Tensor,
        action_high: Tensor,
        net_arch: Sequence[int] = (64, 64),
        activation: str = "relu",
    ):
        super().__init__()
        if obs_dim < 1:
            raise ValueError(f"obs_dim={obs_dim}, expected a positive integer")
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation={activation!r}, expected one of {sorted(ACTIVATIONS)}")
        low = torch.as_tensor(action_low, dtype=torch.float32)
        high = torch.as_tensor(action_high, dtype=torch.float32)
        if low.ndim != 1 or low.shape != high.shape or not bool((high > low).all()):
            raise ValueError(
                f"action bounds low={low.tolist()}, high={high.tolist()}: expected two [nu] vectors with high > low"
            )
        self.obs_dim = int(obs_dim)
        self.action_dim = int(low.numel())
        self.net_arch = [int(width) for width in net_arch]
        self.activation = activation

        layers: list[nn.Module] = []
        width_in = self.obs_dim
        for width in self.net_arch:
            layers += [nn.Linear(width_in, width), ACTIVATIONS[activation]()]
            width_in = width
        self.latent_pi = nn.Sequential(*layers)
        self.mu = nn.Linear(width_in, self.action_dim)
        self.log_std = nn.Linear(width_in, self.action_dim)
        self.register_buffer("action_low", low)
        self.register_buffer("action_high", high)

    @property
    def action_center(self) -> Tensor:
        return (self.action_high + self.action_low) / 2

    @property
    def action_half_range(self) -> Tensor:
        return (self.action_high - self.action_low) / 2

    def gaussian_params(self, obs: Tensor) -> tuple[Tensor, Tensor]:
        """obs [..., obs_dim] -> (mu, log_std) [..., nu] of the pre-squash Gaussian."""
        if obs.shape[-1] != self.obs_dim:
            raise ValueError(f"obs has shape {tuple(obs.shape)}, expected [..., {self.obs_dim}]")
        latent = self.latent_pi(obs.to(self.mu.weight.dtype))
        log_std = self.log_std(latent).clamp(LOG_STD_MIN, LOG_STD_MAX)
        return self.mu(latent), log_std

    def forward(self, obs: Tensor) -> Tensor:
        """The deterministic action (what SB3's ``predict(deterministic=True)`` returns): [..., nu]."""
        mu, _ = self.gaussian_params(obs)
        return self.action_center + self.action_half_range * torch.tanh(mu)

    def log_prob(self, obs: Tensor, action: Tensor) -> Tensor:
        """log pi(action | obs) in the units of the action bounds: obs [..., obs_dim], action [..., nu] -> [...].

        Includes the tanh Jacobian and the affine rescaling; actions on or outside the bounds
        are clamped just inside them, so the result stays finite (and very low).
        """
        if action.shape[-1] != self.action_dim:
            raise ValueError(f"action has shape {tuple(action.shape)}, expected [..., {self.action_dim}]")
        mu, log_std = self.gaussian_params(obs)
        squashed = (action.to(mu.dtype) - self.action_center) / self.action_half_range
        squashed = squashed.clamp(-1 + SQUASH_EDGE, 1 - SQUASH_EDGE)
        pre_squash = torch.atanh(squashed)
        gaussian = -0.5 * ((pre_squash - mu) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
        # log|d tanh(z)/dz| = log(1 - tanh(z)^2), in the overflow-free form 2 (log 2 - z - softplus(-2z)).
        log_tanh_jacobian = 2 * (math.log(2) - pre_squash - nn.functional.softplus(-2 * pre_squash))
        return (gaussian - log_tanh_jacobian - self.action_half_range.log()).sum(-1)
