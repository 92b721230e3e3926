"""The controlled prior interpolation of eq. 28: U_p(rho) = (1 - rho) U_ref + rho U_learned.

U_ref comes from a higher-budget vanilla MPPI solve (K = 128 in the paper) from the current state,
recomputed at every replan and carried across replans like any MPPI nominal; U_learned is the
learned prior. rho = 0 is the reference plan, rho = 1 the learned-prior OOD condition.
"""
from __future__ import annotations

from typing import Sequence

import torch
from torch import Tensor, nn

from torch_proxpi.mppi import MPPI
from torch_proxpi.tasks.base import Scene

# The reference draws its own noise stream, never the draws of the controller under test.
REFERENCE_SEED_OFFSET = 1_000_003


class ReferencePlanner(nn.Module):
    """U_ref: the improved plan of a closed-loop MPPI on the task cost (its ``rollout_cost``)."""

    def __init__(self, controller: MPPI):
        super().__init__()
        if controller.rollout_cost is None:
            raise ValueError("the reference controller needs rollout_cost=(state, V) -> S, the task cost")
        self.controller = controller

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        self.controller.reset(batch_size, seeds=[REFERENCE_SEED_OFFSET + int(s) for s in seeds])

    def forward(self, state: Tensor, scene: Scene) -> Tensor:
        _, info = self.controller(state)
        return info["nominal"]


class InterpolatedPrior(nn.Module):
    """(1 - rho) * reference + rho * learned, both computed from the current state."""

    def __init__(self, reference: ReferencePlanner, learned: nn.Module, rho: float):
        super().__init__()
        if not 0.0 <= rho <= 1.0:
            raise ValueError(f"rho must be in [0, 1], got {rho}")
        self.reference, self.learned, self.rho = reference, learned, float(rho)
        self.horizon, self.action_dim = learned.horizon, learned.action_dim
        self.source_files = learned.source_files

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        self.reference.reset(batch_size, seeds)
        self.learned.reset(batch_size, seeds)

    def forward(self, state: Tensor, scene: Scene) -> Tensor:
        return torch.lerp(self.reference(state, scene), self.learned(state, scene), self.rho)
