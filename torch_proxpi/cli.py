"""``python -m torch_proxpi``: one run (all seeds in one batch) -> results.json + diagnostics.npz."""
from __future__ import annotations

import sys
import time
from pathlib import Path

import hydra
import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import DictConfig

from torch_proxpi import __version__
from torch_proxpi.mppi import MPPI
from torch_proxpi.prior_plan import PriorPlan
from torch_proxpi.priors.interpolation import InterpolatedPrior, ReferencePlanner
from torch_proxpi.results import RESULTS_NAME, read_results, write_diagnostics, write_results
from torch_proxpi.runner import EpisodeLog, run_episodes, trajectory_cost
from torch_proxpi.schemes import Scheme
from torch_proxpi.tasks.base import Task


def resolve_device(name: str) -> torch.device:
    device = torch.device(name)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device={name!r} but this machine has no CUDA device; use device=cpu")
    return device


INTERPOLATION_KEYS = ("rho", "reference_samples")


def learned_prior_config(prior_cfg: DictConfig) -> dict:
    """The prior config less the interpolation keys: what builds the learned prior itself."""
    return {k: v for k, v in prior_cfg.items() if k not in INTERPOLATION_KEYS}


def make_mppi(cfg: DictConfig, task: Task, num_samples: int, sigma: torch.Tensor, temperature: float,
              rollout_cost, scheme: Scheme | None = None) -> MPPI:
    low, high = task.action_bounds()
    return MPPI(horizon=cfg.controller.T, action_dim=task.action_dim, num_samples=num_samples, sigma=sigma,
                temperature=temperature, scheme=scheme, noise=cfg.controller.noise, action_low=low,
                action_high=high, rollout_cost=rollout_cost)


def build_prior(cfg: DictConfig, task: Task, sigma: torch.Tensor, task_cost):
    """The configured learned prior, wrapped in the interpolation of eq. 28 when prior.rho is set.

    The reference of eq. 28 is a vanilla MPPI at the task's own sigma and lambda, reference_samples rollouts.
    """
    learned = instantiate(learned_prior_config(cfg.prior), task=task, horizon=cfg.controller.T)
    rho = cfg.prior.get("rho")
    if rho is None:
        return learned
    reference = make_mppi(cfg, task, cfg.prior.reference_samples, sigma, cfg.task.controller_defaults.lam, task_cost)
    return InterpolatedPrior(ReferencePlanner(reference), learned, rho)


def prior_planner(prior, with_log_prob: bool):
    """(state, scene) -> PriorPlan: the prior recomputed from the current state at every replan."""

    def plan(state, scene) -> PriorPlan:
        actions = prior(state, scene.goal)
        if not with_log_prob:
            return PriorPlan(actions)
        return PriorPlan(actions, lambda samples: prior.log_prob(state, scene.goal, samples))

    return plan


def finished_run(output_dir: Path, cfg: DictConfig) -> dict | None:
    """The valid results of this very configuration already in ``output_dir`` (a resumed sweep), if any."""
    record = read_results(output_dir / RESULTS_NAME)
    if record is None:
        return None
    choices = HydraConfig.get().runtime.choices
    same = (record["task"] == choices.task and record["scheme"] == choices.scheme
            and record["seeds"] == cfg.seeds and record.get("seed") == cfg.seed and record["K"] == cfg.controller.K
            and record["T"] == cfg.controller.T and record["ood"] == bool(cfg.task.ood)
            and record["sigma_scale"] == cfg.controller.sigma_scale and record["lam"] == cfg.controller.lam
            and record["alpha"] == cfg.scheme.get("alpha") and record["rho"] == cfg.prior.get("rho"))
    return record if same else None


def run(cfg: DictConfig, output_dir: Path) -> dict:
    if cfg.seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {cfg.seeds}")
    if cfg.threads < 1:
        raise ValueError(f"threads must be >= 1, got {cfg.threads}")
    torch.set_num_threads(cfg.threads)
    if cfg.resume and (record := finished_run(output_dir, cfg)) is not None:
        print(f"{output_dir}: valid results already there, skipped (resume=false reruns)")
        return record
    device = resolve_device(cfg.device)
    dtype = torch.get_default_dtype()

    task: Task = instantiate(cfg.task, _convert_="all")
    seeds = list(range(cfg.seed, cfg.seed + cfg.seeds))
    env = task.make_env(seeds, ood=cfg.task.ood)
    model = task.make_planning_model(env, cfg.controller.backend)
    scene = env.scene.to(device, dtype)
    scheme = instantiate(cfg.scheme)
    if scheme.needs_log_prob and cfg.prior.get("rho") is not None:
        raise ValueError(f"{type(scheme).__name__} needs the prior's likelihood, which the interpolated prior "
                         f"(prior.rho={cfg.prior.rho}) does not have")
    task_sigma = torch.as_tensor(cfg.task.controller_defaults.sigma, dtype=dtype)
    task_cost = trajectory_cost(task, model, scene)
    prior = build_prior(cfg, task, task_sigma, task_cost).to(device) if scheme.uses_prior else None
    if isinstance(prior, InterpolatedPrior):
        prior.reset(len(seeds), seeds)

    controller = make_mppi(cfg, task, cfg.controller.K, task_sigma * cfg.controller.sigma_scale, cfg.controller.lam,
                           trajectory_cost(task, model, scene, residual=scheme.uses_residual_cost), scheme).to(device)
    plan = prior_planner(prior, scheme.needs_log_prob) if prior is not None else None

    start = time.perf_counter()
    log = run_episodes(env, controller, plan, task_cost, seeds, task.episode_steps,
                       common_temperature=cfg.task.controller_defaults.lam,
                       name=task.name, show_progress=cfg.show_progress)
    wall = time.perf_counter() - start

    record = results_record(cfg, scheme, uses_prior=prior is not None, log=log, wall=wall,
                            steps=task.episode_steps, device=device)
    write_diagnostics(output_dir, log.arrays())
    write_results(output_dir, record)
    return record


def results_record(cfg: DictConfig, scheme: Scheme, uses_prior: bool, log: EpisodeLog, wall: float, steps: int,
                   device: torch.device) -> dict:
    """The results.json record of DESIGN.md section 3, plus seed, backend and ESS quartiles."""
    choices = HydraConfig.get().runtime.choices
    own_ess = log.ess_over_k_quartiles()
    return {
        "task": choices.task, "ood": bool(cfg.task.ood), "scheme": choices.scheme,
        "prior": choices.prior if uses_prior else None, "seeds": cfg.seeds, "seed": cfg.seed,
        "K": cfg.controller.K, "T": cfg.controller.T, "sigma_scale": cfg.controller.sigma_scale,
        "lam": cfg.controller.lam, "alpha": getattr(scheme, "alpha", None), "rho": cfg.prior.get("rho"),
        "progress": log.progress.tolist(), "progress_mean": float(np.mean(log.progress)),
        "progress_std": float(np.std(log.progress)), "collisions": int(log.collided.sum()),
        "ess_over_k_median": own_ess[1], "ess_over_k_quartiles": own_ess,
        "task_ess_over_k_quartiles": log.ess_over_k_quartiles(common=True), "reset_fraction": log.reset_fraction(),
        "wall_s": wall, "control_steps_per_s": cfg.seeds * steps / wall,
        "device": str(device), "backend": cfg.controller.backend, "version": __version__,
    }


@hydra.main(config_path="pkg://torch_proxpi.conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Returns the mean progress, the objective of Hydra's Optuna sweeper."""
    output_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        record = run(cfg, output_dir)
    except (ValueError, FileNotFoundError, InstantiationException) as error:
        # A config object that refused its arguments: report its own reason, on one line.
        reason = error.__cause__ if isinstance(error, InstantiationException) and error.__cause__ else error
        sys.exit(f"error: {reason}")
    print(f"{record['task']} ood={record['ood']} {record['scheme']}: progress {record['progress_mean']:.3f} "
          f"+- {record['progress_std']:.3f}, {record['collisions']}/{record['seeds']} collisions, "
          f"{record['wall_s']:.1f} s -> {output_dir / RESULTS_NAME}")
    return record["progress_mean"]
