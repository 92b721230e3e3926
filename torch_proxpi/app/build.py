"""The controller and the prior a run's config asks for."""
from __future__ import annotations

import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from torch_proxpi.app.runner import TaskCost
from torch_proxpi.app.settings import ControllerSettings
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


def make_mppi(settings: ControllerSettings, task: Task, rollout_cost, scheme: Scheme | None = None) -> MPPI:
    low, high = task.action_bounds()
    return MPPI(horizon=settings.T, action_dim=task.action_dim, num_samples=settings.K, sigma=settings.sigma,
                temperature=settings.lam, scheme=scheme, noise=settings.noise, noise_knots=settings.knots,
                action_low=low, action_high=high, rollout_cost=rollout_cost, compile=settings.compile)


def build_scheme(scheme_cfg: DictConfig, settings: ControllerSettings) -> Scheme:
    """The configured scheme; a ``tolerance: null`` (the adaptive ProxPI's) is the run's temperature."""
    if "tolerance" in scheme_cfg and scheme_cfg.tolerance is None:
        return instantiate(scheme_cfg, tolerance=settings.lam)
    return instantiate(scheme_cfg)


def build_prior(cfg: DictConfig, task: Task, settings: ControllerSettings, task_cost: TaskCost) -> Prior:
    """The configured learned prior, wrapped in the interpolation of eq. 28 when prior.rho is set.

    The reference of eq. 28 is a vanilla MPPI at the task's own sigma and (vanilla) lambda, with
    reference_samples rollouts and reference_iterations updates per replan, "fresh" or "carried" (prior.reference).
    """
    learned = instantiate(learned_prior_config(cfg.prior), task=task, horizon=settings.T)
    rho = cfg.prior.get("rho")
    if rho is None:
        return learned
    reference = make_mppi(settings.reference(cfg.prior.reference_samples), task, task_cost)
    planner = ReferencePlanner(reference, cfg.prior.reference, cfg.prior.reference_iterations)
    return InterpolatedPrior(planner, learned, rho)
