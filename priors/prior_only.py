"""The prior alone in closed loop on the plant (no MPPI): it executes the first action of its own plan."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import torch
from torch import Tensor

from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Task


@dataclass(frozen=True)
class PriorOnlyResult:
    """Per-seed outcome, each [B]."""

    progress: Tensor
    collided: Tensor


@torch.no_grad()
def run_prior_only(task: Task, prior: Prior, seeds: Sequence[int], ood: bool) -> PriorOnlyResult:
    """All seeds as one batch for ``task.episode_steps`` control steps, scored by the task's own metric."""
    env = task.make_env(seeds, ood)
    try:
        state = env.reset()
        prior.reset(env.batch_size, list(seeds))
        for _ in range(task.episode_steps):
            state = env.step(prior(state, env.scene)[:, 0].to(state.dtype))
        return PriorOnlyResult(task.progress(env.trace(), env.scene), env.collided())
    finally:
        env.close()


def evaluate_both_worlds(task: Task, prior: Prior, first_seed: int, seeds: int) -> dict:
    """Prior-only mean progress and collision count in the ID and OOD worlds."""
    scores = {}
    for world, ood in (("id", False), ("ood", True)):
        result = run_prior_only(task, prior, range(first_seed, first_seed + seeds), ood=ood)
        scores[world] = {
            "progress_mean": float(result.progress.mean()),
            "progress_std": float(result.progress.std(unbiased=False)),
            "collisions": int(result.collided.sum()),
            "seeds": seeds,
        }
    return scores
