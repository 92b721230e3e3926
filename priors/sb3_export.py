"""Copy a trained SB3 SAC actor into a :class:`TanhGaussianActor` (training-time only: imports SB3)."""
from __future__ import annotations

import torch
from stable_baselines3 import SAC
from stable_baselines3.common.torch_layers import FlattenExtractor

from torch_proxpi.priors.tanh_gaussian_actor import ACTIVATIONS, TanhGaussianActor


def actor_from_sb3(model: SAC) -> TanhGaussianActor:
    sb3_actor = model.actor
    if sb3_actor.use_sde:
        raise ValueError("SAC model uses gSDE (use_sde=True), expected the plain state-dependent Gaussian actor")
    if not isinstance(sb3_actor.features_extractor, FlattenExtractor):
        raise ValueError(
            f"SAC features extractor is {type(sb3_actor.features_extractor).__name__}, expected FlattenExtractor"
        )
    names = {cls: name for name, cls in ACTIVATIONS.items()}
    if sb3_actor.activation_fn not in names:
        raise ValueError(f"SAC activation_fn is {sb3_actor.activation_fn.__name__}, expected one of {sorted(ACTIVATIONS)}")
    space = sb3_actor.action_space
    actor = TanhGaussianActor(
        obs_dim=sb3_actor.features_dim,
        action_low=torch.as_tensor(space.low),
        action_high=torch.as_tensor(space.high),
        net_arch=sb3_actor.net_arch,
        activation=names[sb3_actor.activation_fn],
    )
    for name in ("latent_pi", "mu", "log_std"):
        getattr(actor, name).load_state_dict(getattr(sb3_actor, name).state_dict())
    return actor.to(torch.float32)
