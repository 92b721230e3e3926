"""The contract every learned prior implements: observations of the current state -> U_p [B, T, nu].

All four prior families (SAC rolled out in closed loop, flow matching predicting the whole sequence,
locomotion policies held constant, ACT predicting a chunk) and the wrappers (the interpolation of
eq. 28) are ``nn.Module``s, so a prior shares the controller's device and autograd graph.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Protocol, runtime_checkable

from torch import Tensor

from torch_proxpi.contract.task import Scene


@runtime_checkable
class Prior(Protocol):
    """Called once per control period, before the controller's update, with the plant's state.

    horizon, action_dim: U_p is [B, horizon, action_dim].
    source_files: every checkpoint or model file it loaded (their sha256 goes into results.json).
    log_prob (optional, Residual-MPPI needs it): (state, scene, samples [B, K, T, nu]) -> [B, K].
    episode_info (optional): () -> a JSON-able dict of what the prior did this episode that a reader of
    results.json must know (e.g. the locomotion policy's held non-finite outputs); it lands as ``prior_info``.
    episode_memory (optional, False when absent): True where a call's output depends on the episode so far
    (an observation history, a carried plan) and not on (state, scene) alone; replaying stored states
    through such a prior (fine-tuning's replay) would feed it a history that is not theirs.
    uses_planning_model (optional, False when absent): True where a call rolls out on the run's planning model
    (the interpolation's reference MPPI). The runner then queries it before the controller's rollout, never
    beside it (a planning model's threads and buffers serve one rollout at a time).
    """

    horizon: int
    action_dim: int
    source_files: tuple[Path, ...]

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        """Start B episodes: forget history and carried plans; seed any randomness per problem."""

    def __call__(self, state: Tensor, scene: Scene) -> Tensor:
        """state [B, nx] -> U_p [B, horizon, action_dim]."""


def has_log_prob(prior: Prior) -> bool:
    return callable(getattr(prior, "log_prob", None))


def has_episode_memory(prior: Prior) -> bool:
    return bool(getattr(prior, "episode_memory", False))


def uses_planning_model(prior: Prior) -> bool:
    return bool(getattr(prior, "uses_planning_model", False))


def episode_info(prior: Prior | None) -> dict:
    """The prior's optional ``episode_info()``, else nothing."""
    report = getattr(prior, "episode_info", None)
    return report() if callable(report) else {}
