"""The prior alone in closed loop on the plant (no MPPI), scored with the low-DoF progress of eq. (24)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import torch
from torch import Tensor

from torch_proxpi.tasks.base import Task
from torch_proxpi.tasks.metrics import progress


@dataclass(frozen=True)
class PriorOnlyResult:
    """Per-seed outcome, each [B]."""

    progress: Tensor
    collided: Tensor
    final_error: Tensor


@torch.no_grad()
def run_prior_only(task: Task, policy: Callable[[Tensor], Tensor], seeds: Sequence[int], ood: bool) -> PriorOnlyResult:
    """All seeds as one batch: u = policy(obs(x, goal)) for ``task.episode_steps`` control steps."""
    env = task.make_env(seeds, ood)
    state = env.reset()
    initial_error = env.position_error()
    errors = []
    for _ in range(task.episode_steps):
        action = policy(task.observation(state, env.scene.goal)).to(state.dtype)
        state = env.step(action)
        errors.append(env.position_error())
    collided = env.collided()
    return PriorOnlyResult(progress(torch.stack(errors, dim=1), initial_error, collided), collided, errors[-1])


def evaluate_both_worlds(task: Task, policy: Callable[[Tensor], Tensor], first_seed: int, seeds: int) -> dict:
    """Prior-only mean progress and collision count in the ID and OOD worlds."""
    scores = {}
    for world, ood in (("id", False), ("ood", True)):
        result = run_prior_only(task, policy, range(first_seed, first_seed + seeds), ood=ood)
        scores[world] = {
            "progress_mean": float(result.progress.mean()),
            "progress_std": float(result.progress.std(unbiased=False)),
            "collisions": int(result.collided.sum()),
            "seeds": seeds,
        }
    return scores
