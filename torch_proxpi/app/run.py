"""One run of a config: all seeds in one batch -> results.json + diagnostics.npz (+ a video on request)."""
from __future__ import annotations

import time
from pathlib import Path

import torch
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig

from torch_proxpi.app.build import build_prior, make_mppi, resolve_device
from torch_proxpi.app.finetune import run_finetune
from torch_proxpi.app.identity import PACKAGE_DIR, finished_run, run_identity
from torch_proxpi.app.provenance import file_hashes, git_commit
from torch_proxpi.app.record import results_record
from torch_proxpi.app.results import write_diagnostics, write_results
from torch_proxpi.app.schema import check_task_keys
from torch_proxpi.app.runner import Diagnostics, EpisodeLog, TaskCost, run_episodes
from torch_proxpi.contract.prior import episode_info, has_log_prob
from torch_proxpi.contract.task import Task, temperature_for
from torch_proxpi.priors.interpolation import InterpolatedPrior
from torch_proxpi.schemes import Scheme


def run(cfg: DictConfig, output_dir: Path) -> dict:
    if cfg.seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {cfg.seeds}")
    if cfg.threads < 1:
        raise ValueError(f"threads must be >= 1, got {cfg.threads}")
    check_task_keys(cfg.task)
    torch.set_num_threads(cfg.threads)
    identity = run_identity(cfg)
    if cfg.resume and (record := finished_run(output_dir, identity)) is not None:
        print(f"{output_dir}: valid results of this configuration already there, skipped (resume=false reruns)")
        return record
    if cfg.get("finetune") is not None:  # +experiment=finetune: tune the prior, score it before and after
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
        record_diagnostics = task.diagnostics_by_default if cfg.diagnostics is None else cfg.diagnostics
        diagnostics = Diagnostics(task_cost, task.lam_for("vanilla")) if record_diagnostics else None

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
    from torch_proxpi.app.render import RenderUnavailable, episode_video

    path = output_dir / f"seed{cfg.seed}.mp4"
    try:
        episode_video(task, cfg.seed, bool(cfg.task.ood), log.states[0], path)
    except RenderUnavailable as error:
        print(f"render: no video ({error})")
    else:
        print(f"render: {path}")
