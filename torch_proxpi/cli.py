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
from omegaconf import DictConfig, OmegaConf

from torch_proxpi import __version__
from torch_proxpi.mppi import MPPI
from torch_proxpi.priors.base import Prior, episode_info, has_log_prob
from torch_proxpi.priors.interpolation import InterpolatedPrior, ReferencePlanner
from torch_proxpi.provenance import config_hash, file_hashes, files_unchanged, git_commit, result_config
from torch_proxpi.results import RESULTS_NAME, read_results, write_diagnostics, write_results
from torch_proxpi.runner import Diagnostics, EpisodeLog, TaskCost, episode_statistics, run_episodes, throughput
from torch_proxpi.schemes import Scheme
from torch_proxpi.tasks.base import Task, temperature_for

INTERPOLATION_KEYS = ("rho", "reference", "reference_samples", "reference_iterations")
PACKAGE_DIR = Path(__file__).resolve().parent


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


def run_identity(cfg: DictConfig) -> dict:
    """What identifies this run's result: its resolved config (less what cannot change it) and that config's hash."""
    config = result_config(OmegaConf.to_container(cfg, resolve=True))
    config["choices"] = {k: HydraConfig.get().runtime.choices.get(k) for k in ("task", "scheme", "prior")}
    return {"config": config, "config_sha256": config_hash(config)}


def finished_run(output_dir: Path, identity: dict) -> dict | None:
    """The valid results of this very configuration already in ``output_dir`` (a resumed sweep), if any:
    the same config hash, and every file that run loaded still the same."""
    record = read_results(output_dir / RESULTS_NAME)
    if record is None or record.get("config_sha256") != identity["config_sha256"]:
        return None
    return record if files_unchanged(record.get("files_sha256", {})) else None


def run(cfg: DictConfig, output_dir: Path) -> dict:
    if cfg.seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {cfg.seeds}")
    if cfg.threads < 1:
        raise ValueError(f"threads must be >= 1, got {cfg.threads}")
    torch.set_num_threads(cfg.threads)
    identity = run_identity(cfg)
    if cfg.resume and (record := finished_run(output_dir, identity)) is not None:
        print(f"{output_dir}: valid results of this configuration already there, skipped (resume=false reruns)")
        return record
    if cfg.get("finetune") is not None:  # +experiment=finetune: tune the prior, score it before and after
        from torch_proxpi.finetune.experiment import run_finetune  # here: it imports this module
        return run_finetune(cfg, output_dir)
    device = resolve_device(cfg.device)
    dtype = torch.get_default_dtype()
    scheme_name = HydraConfig.get().runtime.choices.scheme

    task: Task = instantiate(cfg.task, _convert_="all")
    scheme: Scheme = instantiate(cfg.scheme)
    seeds = list(range(cfg.seed, cfg.seed + cfg.seeds))
    env = task.make_env(seeds, ood=cfg.task.ood)
    model = task.make_planning_model(env, cfg.controller.backend, threads=cfg.threads)
    try:
        scene = env.scene.to(device, dtype)
        task_cost = TaskCost(task, model, scene)
        control_cost = TaskCost(task, model, scene, residual=True) if scheme.uses_residual_cost else task_cost
        task_sigma = torch.as_tensor(cfg.task.controller_defaults.sigma, dtype=dtype)
        prior = build_prior(cfg, task, task_sigma, task_cost).to(device) if scheme.uses_prior else None
        if scheme.needs_log_prob and not has_log_prob(prior):
            raise ValueError(f"{type(scheme).__name__} needs the prior's likelihood, which prior="
                             f"{HydraConfig.get().runtime.choices.prior}"
                             f"{' interpolated (prior.rho)' if isinstance(prior, InterpolatedPrior) else ''} lacks")
        lam = temperature_for(cfg.controller.lam, scheme_name)
        controller = make_mppi(cfg, task, cfg.controller.K, task_sigma * cfg.controller.sigma_scale, lam,
                               control_cost, scheme).to(device)
        diagnostics = Diagnostics(task_cost, task.lam_for("vanilla")) if cfg.diagnostics else None

        start = time.perf_counter()
        log = run_episodes(env, task, controller, prior, control_cost, seeds, task.episode_steps, diagnostics,
                           name=task.name, show_progress=cfg.show_progress)
        wall = time.perf_counter() - start
    finally:
        model.close()
        env.close()

    files = [*task.source_files, *(prior.source_files if prior is not None else ())]
    arrays = log.arrays()
    record = results_record(cfg, scheme, lam, prior is not None, log, arrays, wall, task.episode_steps, device)
    record.update(identity, files_sha256=file_hashes(files), git=git_commit(PACKAGE_DIR))
    if prior_info := episode_info(prior):
        record["prior_info"] = prior_info
    write_diagnostics(output_dir, arrays)
    write_results(output_dir, record)
    if cfg.render:
        write_video_of_first_seed(task, cfg, log, output_dir)
    return record


def write_video_of_first_seed(task: Task, cfg: DictConfig, log: EpisodeLog, output_dir: Path) -> None:
    """``render=true``: the first seed's episode as an MP4; a machine that cannot render says why and goes on."""
    from torch_proxpi.render import RenderUnavailable, episode_video

    path = output_dir / f"seed{cfg.seed}.mp4"
    try:
        episode_video(task, cfg.seed, bool(cfg.task.ood), log.states[0], path)
    except RenderUnavailable as error:
        print(f"render: no video ({error})")
    else:
        print(f"render: {path}")


def results_record(cfg: DictConfig, scheme: Scheme, lam: float, uses_prior: bool, log: EpisodeLog,
                   arrays: dict[str, np.ndarray], wall: float, steps: int, device: torch.device) -> dict:
    """The results.json record of DESIGN.md section 3, plus seed, backend, ESS quartiles and timing."""
    choices = HydraConfig.get().runtime.choices
    return {
        "task": choices.task, "ood": bool(cfg.task.ood), "scheme": choices.scheme,
        "prior": choices.prior if uses_prior else None, "seeds": cfg.seeds, "seed": cfg.seed,
        "K": cfg.controller.K, "T": cfg.controller.T, "sigma_scale": cfg.controller.sigma_scale,
        "lam": lam, "alpha": getattr(scheme, "alpha", None), "rho": cfg.prior.get("rho"),
        **episode_statistics(arrays),
        "wall_s": wall, "controller_s": log.timing["controller"], "diagnostics_s": log.timing["diagnostics"],
        "plant_s": log.timing["plant"], **throughput(cfg.seeds * steps, wall, log.timing["controller"]),
        "device": str(device), "backend": cfg.controller.backend, "version": __version__,
        **({"plant_info": log.plant_info} if log.plant_info else {}),
        **({"task_info": log.task_info} if log.task_info else {}),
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
