"""The controller and the prior a run's config asks for."""
from __future__ import annotations

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from torch_proxpi.app.runner import TaskCost
from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Task
from torch_proxpi.mppi import MPPI
from torch_proxpi.priors.interpolation import InterpolatedPrior, ReferencePlanner
from torch_proxpi.schemes import Scheme

INTERPOLATION_KEYS = ("rho", "reference", "reference_samples", "reference_iterations")


def resolve_device(name: str) -> torch.device:
    device = torch.device(name)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device={name!r} but this machine has no CUDA device; use device=cpu")
    return device


def learned_prior_config(prior_cfg: DictConfig) -> dict:
    """The prior config less the interpolation keys: what builds the learned prior itself."""
    return {k: v for k, v in prior_cfg.items() if k not in INTERPOLATION_KEYS}


def make_mppi(cfg: DictConfig, task: Task, num_samples: int, sigma: torch.Tensor, temperature: float,
              rollout_cost, scheme: Scheme | None = None) -> MPPI:
    low, high = task.action_bounds()
    return MPPI(horizon=cfg.controller.T, action_dim=task.action_dim, num_samples=num_samples, sigma=sigma,
                temperature=temperature, scheme=scheme, noise=cfg.controller.noise, noise_knots=cfg.controller.knots,
                action_low=low, action_high=high, rollout_cost=rollout_cost)


def build_prior(cfg: DictConfig, task: Task, sigma: torch.Tensor, task_cost: TaskCost) -> Prior:
    """The configured learned prior, wrapped in the interpolation of eq. 28 when prior.rho is set.

    The reference of eq. 28 is a vanilla MPPI at the task's own sigma and (vanilla) lambda, with
    reference_samples rollouts and reference_iterations updates per replan, "fresh" or "carried" (prior.reference).
    """
    learned = instantiate(learned_prior_config(cfg.prior), task=task, horizon=cfg.controller.T)
    rho = cfg.prior.get("rho")
    if rho is None:
        return learned
    reference = make_mppi(cfg, task, cfg.prior.reference_samples, sigma, task.lam_for("vanilla"), task_cost)
    planner = ReferencePlanner(reference, cfg.prior.reference, cfg.prior.reference_iterations)
    return InterpolatedPrior(planner, learned, rho)
