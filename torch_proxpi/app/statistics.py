"""A batch of episodes summarised for results.json, from its log's arrays (the run's own, or pooled blocks')."""
from __future__ import annotations

from typing import Optional

import numpy as np

# What a scheme records at each update (Scheme.update_statistics): an adaptive scheme's alpha_t, a mixture's
# prior_share (the weight on its prior-centred half).
SCHEME_STATISTICS = ("alpha_t", "prior_share")
# The log's arrays laid out [N replans, B seeds]; every other array has the seeds first.
REPLAN_MAJOR = ("ess_over_k", "task_ess_over_k", "nominal_cost", "prior_cost", *SCHEME_STATISTICS)


def reset_fraction(prior_cost: Optional[np.ndarray], nominal_cost: Optional[np.ndarray]) -> Optional[float]:
    """Per-seed fraction of replans where re-centring on the prior costs more (Delta J_reset > 0), seed mean.

    Costs are [N, B]. The first replan is left out: its U^- is the initial nominal, not a carried one.
    """
    if prior_cost is None or len(prior_cost) < 2:
        return None
    return float(np.mean(np.mean(prior_cost[1:] > nominal_cost[1:], axis=0)))


def episode_statistics(arrays: dict[str, np.ndarray]) -> dict:
    """The results record's statistics of a batch of episodes, from its log's arrays (EpisodeLog.arrays(),
    or the diagnostics file that holds them)."""
    progress = arrays["progress"]
    own = ess_quartiles(arrays.get("ess_over_k"))
    return {"progress": progress.tolist(), "progress_mean": float(np.mean(progress)),
            "progress_std": float(np.std(progress)), "collisions": int(arrays["collided"].sum()),
            "ess_over_k_median": own[1] if own else None, "ess_over_k_quartiles": own,
            "task_ess_over_k_quartiles": ess_quartiles(arrays.get("task_ess_over_k")),
            "reset_fraction": reset_fraction(arrays.get("prior_cost"), arrays.get("nominal_cost")),
            **{key: value_range(arrays[key]) for key in SCHEME_STATISTICS if key in arrays}}


def value_range(values: np.ndarray) -> dict:
    """Median, min and max over every replan [N] and seed [B], and each seed's median over its replans."""
    return {"median": float(np.median(values)), "min": float(np.min(values)), "max": float(np.max(values)),
            "per_seed_median": np.median(values, axis=0).tolist()}


def throughput(control_steps: int, wall_s: float, controller_s: float) -> dict:
    """Control periods per second of wall time and of controller time alone."""
    return {"control_steps_per_s": control_steps / wall_s,
            "controller_steps_per_s": control_steps / max(controller_s, 1e-12)}


def ess_quartiles(ess_over_k: Optional[np.ndarray]) -> Optional[list[float]]:
    """[q25, median, q75] over seeds of each seed's median ESS/K [N, B] over its replans; None when it was
    not recorded, or the scheme forms no importance weights (NaN)."""
    if ess_over_k is None or not np.isfinite(ess_over_k).all():
        return None
    return np.quantile(np.median(ess_over_k, axis=0), [0.25, 0.5, 0.75]).tolist()
