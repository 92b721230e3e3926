"""Closed-loop episodes: all seeds of a run stepped together as one batch."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import torch
from torch import Tensor
from tqdm import tqdm

from torch_proxpi.mppi import MPPI
from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.tasks.base import Env, PlanningModel, Scene, Task
from torch_proxpi.tasks.metrics import progress
from torch_proxpi.weights import effective_sample_size, softmax_weights

PlanFn = Callable[[Tensor, Scene], PriorPlan]  # (state [B, nx], scene) -> the prior's plan at this replan


@dataclass
class EpisodeLog:
    """What one batch of episodes did; every array is numpy, replans along the first axis."""

    progress: np.ndarray  # [B]
    collided: np.ndarray  # [B] bool
    ess_over_k: np.ndarray  # [N, B] under the scheme's own weights
    task_ess_over_k: np.ndarray  # [N, B] of softmax(-S / common_temperature) over the same samples (Fig. 8)
    nominal_cost: np.ndarray  # [N, B] task cost S(U^-) of the carried (shifted) nominal
    prior_cost: Optional[np.ndarray]  # [N, B] task cost S(U_p), None without a prior
    positions: np.ndarray  # [B, N + 1, 2] executed path of the tracked point
    errors: np.ndarray  # [B, N] e_p after each step
    goal: np.ndarray  # [B, 2]
    obstacles: np.ndarray  # [B, M, 3] circles (x, y, r)

    def arrays(self) -> dict[str, np.ndarray]:
        """Everything, for the compressed diagnostics file (absent prior costs are left out)."""
        return {k: v for k, v in vars(self).items() if v is not None}

    def reset_fraction(self) -> Optional[float]:
        """Per-seed fraction of replans where re-centring on the prior costs more (Delta J_reset > 0), seed mean."""
        if self.prior_cost is None:
            return None
        return float(np.mean(np.mean(self.prior_cost > self.nominal_cost, axis=0)))

    def ess_over_k_quartiles(self, common: bool = False) -> list[float]:
        """[q25, median, q75] over seeds of each seed's median ESS/K over its replans.

        common: weights from the task cost alone at the common temperature instead of the scheme's own.
        """
        ess = self.task_ess_over_k if common else self.ess_over_k
        return np.quantile(np.median(ess, axis=0), [0.25, 0.5, 0.75]).tolist()


def trajectory_cost(task: Task, model: PlanningModel, scene: Scene, residual: bool = False):
    """(state [B, nx], V [B, K, T, nu]) -> S [B, K] through the planning model."""
    cost = task.residual_cost if residual else task.cost

    def evaluate(state: Tensor, samples: Tensor) -> Tensor:
        return cost(state, model.rollout(state, samples), samples, scene)

    return evaluate


def run_episodes(env: Env, controller: MPPI, plan: Optional[PlanFn], task_cost, seeds: list[int], steps: int,
                 common_temperature: float, name: str = "episodes", show_progress: bool = True) -> EpisodeLog:
    """Run ``steps`` control periods of every seed's episode.

    task_cost: the full task cost (state, V) -> S, for the diagnostics S(U^-) and S(U_p); the
    controller scores its samples with its own rollout_cost (the residual one for Residual-MPPI).
    common_temperature: the lambda under which every scheme's samples are also weighted by the
    task cost alone, so that their ESS compare (Sec. IV-H).
    """
    dtype, device = controller.sigma.dtype, controller.sigma.device
    scene = env.scene.to(device, dtype)  # the prior runs beside the controller, on its device
    state = env.reset().to(device, dtype)
    controller.reset(env.batch_size, seeds=seeds)
    ess, task_ess, nominal_cost, prior_cost = [], [], [], []
    with torch.no_grad():
        for _ in tqdm(range(steps), desc=name, disable=not show_progress, leave=False):
            prior = plan(state, scene) if plan is not None else None
            candidates = [controller.nominal] + ([prior.actions] if prior is not None else [])
            costs = task_cost(state, torch.stack(candidates, dim=1))
            nominal_cost.append(costs[:, 0])
            if prior is not None:
                prior_cost.append(costs[:, 1])
            action, info = controller(state, prior=prior)
            ess.append(info["ess"] / controller.num_samples)
            # info["costs"] is already the task cost, except where the scheme scored a residual cost.
            costs = task_cost(state, info["samples"]) if controller.scheme.uses_residual_cost else info["costs"]
            task_weights, _ = softmax_weights(costs, common_temperature)
            task_ess.append(effective_sample_size(task_weights) / controller.num_samples)
            state = env.step(action.to(torch.get_default_dtype()).cpu()).to(device, dtype)

    def stacked(values):
        return torch.stack(values).cpu().numpy()

    errors = env.error_history()
    return EpisodeLog(
        progress=progress(errors, env.initial_error(), env.collided()).numpy(),
        collided=env.collided().numpy(),
        ess_over_k=stacked(ess),
        task_ess_over_k=stacked(task_ess),
        nominal_cost=stacked(nominal_cost),
        prior_cost=stacked(prior_cost) if prior_cost else None,
        positions=env.position_history().numpy(),
        errors=errors.numpy(),
        goal=env.scene.goal.cpu().numpy(),
        obstacles=env.scene.obstacles.cpu().numpy(),
    )
