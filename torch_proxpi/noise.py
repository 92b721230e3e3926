"""Sampling noise: i.i.d. Gaussian per step, or single-instance (one perturbation per sample).

Randomness comes from a ``torch.Generator``: either one for the whole batch, or one per
problem so that problem b draws the same noise whatever else shares its batch.
"""
from __future__ import annotations

from typing import Sequence, Union

import torch
from torch import Tensor

Generators = Union[None, torch.Generator, Sequence[torch.Generator]]


def standard_normal(shape: tuple[int, ...], generator: Generators, dtype: torch.dtype, device: torch.device) -> Tensor:
    """Standard-normal noise of ``shape`` (leading dim B), from one generator or B of them."""
    if generator is None or isinstance(generator, torch.Generator):
        return torch.randn(shape, generator=generator, dtype=dtype, device=device)
    if len(generator) != shape[0]:
        raise ValueError(f"got {len(generator)} generators for a batch of {shape[0]} problems; expected one per problem")
    return torch.stack([torch.randn(shape[1:], generator=g, dtype=dtype, device=device) for g in generator])


class GaussianNoise:
    """delta u_{k,t} ~ N(0, I) independently for every sample and step (eq. 3, before sigma)."""

    def sample(self, batch: int, samples: int, horizon: int, action_dim: int, generator: Generators,
               dtype: torch.dtype, device: torch.device) -> Tensor:
        return standard_normal((batch, samples, horizon, action_dim), generator, dtype, device)


class SingleInstanceNoise:
    """Kim et al. (2025): one constant perturbation per sample, held over the whole horizon."""

    def sample(self, batch: int, samples: int, horizon: int, action_dim: int, generator: Generators,
               dtype: torch.dtype, device: torch.device) -> Tensor:
        once = standard_normal((batch, samples, 1, action_dim), generator, dtype, device)
        return once.expand(batch, samples, horizon, action_dim)


NOISE = {"gaussian": GaussianNoise, "single_instance": SingleInstanceNoise}
