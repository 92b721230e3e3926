"""The episode record of the platform contract (CONTRACT.md), until tasks/base.py carries it."""
from __future__ import annotations

from dataclasses import dataclass

from torch import Tensor


@dataclass
class EpisodeTrace:
    states: Tensor  # [B, N+1, nx] from reset on
    signals: dict[str, Tensor]  # task-named measurements per step, [B, N+1, ...]
    collided: Tensor  # [B] bool
    collision_step: Tensor  # [B] long, first step with a contact, -1 when none
