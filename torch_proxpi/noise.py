"""Sampling noise: i.i.d. Gaussian per step, single-instance (one perturbation per sample), or a spline.

Every kind returns standard-normal-scaled noise [B, K, T, nu]; the scheme multiplies it by sigma.
Randomness comes from a ``torch.Generator``: either one for the whole batch, or one per
problem so that problem b draws the same noise whatever else shares its batch.
"""
from __future__ import annotations

from typing import Optional, Sequence, Union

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


def knot_brackets(horizon: int, knots: int, dtype: torch.dtype, device: torch.device) -> tuple[Tensor, Tensor]:
    """(left [T] long, w [T]): step t lies a fraction w[t] of the way from knot left[t] to knot left[t] + 1.

    Knots sit evenly over the horizon, the first at step 0 and the last at step T - 1, as
    judo places its spline nodes (judo/controller/controller.py, ``spline_timesteps``:
    linspace(0, horizon, num_nodes, endpoint=True)) and hydrax queries its knots
    (hydrax/alg_base.py: tk = linspace(0, plan_horizon, num_knots), tq from tk[0] to tk[-1]).
    """
    if knots == 1:
        return torch.zeros(horizon, dtype=torch.long, device=device), torch.zeros(horizon, dtype=dtype, device=device)
    position = torch.arange(horizon, dtype=dtype, device=device) * ((knots - 1) / (horizon - 1))
    left = position.floor().clamp(max=knots - 2)
    return left.long(), position - left


class SplineNoise:
    """A few knots per sample, each N(0, I), linearly interpolated over the horizon.

    Linear interpolation is judo's default (judo/controller/controller.py, ``spline_order:
    "linear"``) and one of hydrax's three (hydrax/utils/spline.py, ``interp_linear``); chosen over
    zero-order hold (hydrax's default) because the perturbation has no jumps between knots, and
    over cubic because it never overshoots its knots, so sigma bounds every step.

    What sigma means: each knot is N(0, sigma^2) per action dimension (as hydrax's and judo's
    noise levels scale knots). A step a fraction w of the way between two knots is
    (1 - w) k_i + w k_{i+1}, so its marginal std is sigma * sqrt((1 - w)^2 + w^2): sigma at a
    knot, down to sigma / sqrt(2) midway. knots = T gives i.i.d. noise, knots = 1 single-instance.
    """

    def __init__(self, knots: int, horizon: int):
        if not isinstance(knots, int) or not 1 <= knots <= horizon:
            raise ValueError(f"noise_knots must be an integer in [1, horizon={horizon}], got {knots!r}")
        self.knots = knots

    def sample(self, batch: int, samples: int, horizon: int, action_dim: int, generator: Generators,
               dtype: torch.dtype, device: torch.device) -> Tensor:
        knots = standard_normal((batch, samples, self.knots, action_dim), generator, dtype, device)
        left, w = knot_brackets(horizon, self.knots, dtype, device)
        right = (left + 1).clamp(max=self.knots - 1)
        # Elementwise, not a matrix product: a problem's noise is bit-identical whatever shares its batch
        # (index_select: about twice as fast as advanced indexing here).
        return knots.index_select(2, left) * (1.0 - w)[:, None] + knots.index_select(2, right) * w[:, None]


NOISE_KINDS = ("gaussian", "single_instance", "spline")
DEFAULT_KNOTS = 4  # hydrax's default num_knots (hydrax/alg_base.py)


def make_noise(kind: str, horizon: int, knots: Optional[int] = None):
    """The noise of ``kind``; ``knots`` applies to "spline" only (default 4, at most T)."""
    if kind not in NOISE_KINDS:
        raise ValueError(f"noise must be one of {list(NOISE_KINDS)}, got {kind!r}")
    if kind == "spline":
        return SplineNoise(min(DEFAULT_KNOTS, horizon) if knots is None else knots, horizon)
    if knots is not None:
        raise ValueError(f"noise_knots={knots!r} applies only to noise='spline', got noise={kind!r}")
    return GaussianNoise() if kind == "gaussian" else SingleInstanceNoise()
