"""A ``prior`` config's keys: those that build the learned prior, and those that wrap it (the interpolation of
eq. 28, priors/interpolation.py) or say how the runner executes it (priors/requery.py)."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

INTERPOLATION_KEYS = ("rho", "reference", "reference_samples", "reference_iterations")
EXECUTION_KEYS = ("requery_every",)  # how the runner executes the prior (priors/requery.py), not what builds it


def learned_prior_config(prior_cfg: Mapping[str, Any]) -> dict:
    """The prior config less the interpolation and execution keys: what builds the learned prior itself."""
    return {k: v for k, v in prior_cfg.items() if k not in INTERPOLATION_KEYS + EXECUTION_KEYS}
