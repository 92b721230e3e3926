"""``python -m torch_proxpi +experiment=finetune task=nav2d``: fine-tune the prior online, score before and after.

One run: the learned prior is scored alone (no MPPI) and under each compared scheme, in and out of
distribution, on the tuning seeds and on confirmation seeds; then, for every configured loss, a copy
of it is fine-tuned online over a few OOD episodes on the tuning seeds while the run's scheme (ProxPI)
controls, and scored again. The first loss is the headline (its numbers go to ``finetune.prior_alone_*``
and to the record's top-level progress); the others (distillation without gradients through the
controller) measure what the gradient path adds.
"""
from __future__ import annotations

import copy
import time
from pathlib import Path

import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig

from torch_proxpi import __version__
from torch_proxpi.app.build import build_scheme, learned_prior_config, make_mppi, resolve_device
from torch_proxpi.app.identity import PACKAGE_DIR, run_identity
from torch_proxpi.app.provenance import code_identity, file_hashes, git_commit
from torch_proxpi.app.results import write_results
from torch_proxpi.app.runner import TaskCost, run_episodes
from torch_proxpi.app.settings import ControllerSettings
from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Task
from torch_proxpi.finetune.losses import THROUGH_CONTROLLER, make_loss
from torch_proxpi.finetune.through_controller import ThroughController
from torch_proxpi.finetune.tuner import PriorFineTuner
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.prior_only import run_prior_only
from torch_proxpi.schemes import SCHEMES, Scheme

SPLITS = (("id", False), ("ood", True))
# Seeds of a tuning episode beyond the first are offset by this much, so each episode draws fresh noise.
EPISODE_NOISE_STRIDE = 100_000


def prior_alone_view(prior: Prior) -> Prior:
    """The prior as the plant sees it alone: a closed-loop policy prior needs only its first step
    (a horizon-1 view sharing the policy); any other prior is run whole and its first action executed."""
    if isinstance(prior, ClosedLoopPolicyPrior):
        return ClosedLoopPolicyPrior(prior.policy, prior.dynamics, prior.observation, 1, prior.source_files)
    return prior


def summary(progress: np.ndarray, collided: np.ndarray) -> dict:
    return {"progress_mean": float(np.mean(progress)), "progress_std": float(np.std(progress)),
            "collisions": int(np.sum(collided)), "progress": [float(p) for p in progress]}


class Evaluation:
    """Scores a prior alone and under each scheme, both splits, on two seed ranges run as one batch."""

    def __init__(self, cfg: DictConfig, task: Task, settings: ControllerSettings, schemes: dict[str, Scheme],
                 ranges: dict[str, list[int]], device: torch.device):
        self.cfg, self.task, self.settings, self.schemes = cfg, task, settings, schemes
        self.ranges, self.device = ranges, device
        self.seeds = [s for seeds in ranges.values() for s in seeds]

    def split_by_range(self, progress: np.ndarray, collided: np.ndarray) -> dict:
        out, start = {}, 0
        for name, seeds in self.ranges.items():
            out[name] = summary(progress[start:start + len(seeds)], collided[start:start + len(seeds)])
            start += len(seeds)
        return out

    def __call__(self, prior: Prior) -> dict:
        """{range: {"prior_alone" | scheme: {"id" | "ood": summary}}}."""
        scores: dict = {name: {} for name in self.ranges}
        view = prior_alone_view(prior)
        for split, ood in SPLITS:
            alone = run_prior_only(self.task, view.cpu(), self.seeds, ood)
            self._put(scores, "prior_alone", split, alone.progress.numpy(), alone.collided.numpy())
            prior.to(self.device)
            for name, scheme in self.schemes.items():
                log = self.closed_loop(prior, scheme, name, ood)
                self._put(scores, name, split, log.progress, log.collided)
        return scores

    def _put(self, scores: dict, who: str, split: str, progress: np.ndarray, collided: np.ndarray) -> None:
        for name, result in self.split_by_range(progress, collided).items():
            scores[name].setdefault(who, {})[split] = result

    def closed_loop(self, prior: Prior, scheme: Scheme, name: str, ood: bool):
        cfg, task = self.cfg, self.task
        env = task.make_env(self.seeds, ood=ood)
        model = task.make_planning_model(env, self.settings.backend, threads=cfg.threads)
        try:
            cost = TaskCost(task, model, env.scene.to(self.device, torch.get_default_dtype()))
            controller = make_mppi(self.settings.for_scheme(name), task, cost, scheme).to(self.device)
            return run_episodes(env, task, controller, prior, cost, self.seeds, task.episode_steps, None,
                                name=f"{task.name} {name}", show_progress=cfg.show_progress)
        finally:
            model.close()
            env.close()


def tune(cfg: DictConfig, task: Task, settings: ControllerSettings, prior: Prior, loss_name: str, seeds: list[int],
         device: torch.device) -> dict:
    """Online fine-tuning over ``finetune.episodes`` OOD episodes of ``seeds``: one optimizer step per replan."""
    ft = cfg.finetune
    dtype = torch.get_default_dtype()
    scheme = build_scheme(cfg.scheme, settings)
    optimizer = torch.optim.Adam([p for p in prior.parameters() if p.requires_grad], lr=ft.learning_rate)
    loss = make_loss(loss_name, task)
    history = {"loss": [], "grad_norm": [], "progress": []}
    prior.to(device)
    for episode in range(ft.episodes):
        env = task.make_env(seeds, ood=True)
        model = task.make_planning_model(env, settings.backend, threads=cfg.threads)
        try:
            cost = TaskCost(task, model, env.scene.to(device, dtype))
            controller = make_mppi(settings, task, cost, scheme).to(device)
            tuner = PriorFineTuner(ThroughController(controller, prior, cost), loss, optimizer, ft.max_grad_norm)
            tuner.stepper.reset(len(seeds), [s + EPISODE_NOISE_STRIDE * episode for s in seeds])
            state = env.reset().to(device, dtype)
            for _ in range(task.episode_steps):
                scene = env.scene.to(device, dtype)
                cost.scene = scene
                step = tuner.step(state, scene)
                history["loss"].append(step.loss)
                history["grad_norm"].append(step.grad_norm)
                state = env.step(step.action.to(torch.get_default_dtype()).cpu()).to(device, dtype)
            history["progress"].append(float(task.progress(env.trace(), env.scene).mean()))
        finally:
            model.close()
            env.close()
    return history


def headline_keys(before: dict, after: dict) -> dict:
    """finetune.prior_alone_{id,ood}_{before,after}: mean prior-alone progress."""
    return {f"prior_alone_{split}_{when}": scores["prior_alone"][split]["progress_mean"]
            for when, scores in (("before", before), ("after", after)) for split, _ in SPLITS}


def run_finetune(cfg: DictConfig, output_dir: Path) -> dict:
    ft = cfg.finetune
    if not ft.losses:
        raise ValueError("finetune.losses: expected at least one loss, got none")
    if ft.episodes < 1:
        raise ValueError(f"finetune.episodes must be >= 1, got {ft.episodes}")
    device = resolve_device(cfg.device)
    choices = HydraConfig.get().runtime.choices
    scheme_name = choices.scheme
    task: Task = instantiate(cfg.task, _convert_="all")
    if cfg.prior.get("rho") is not None:
        raise ValueError("finetune tunes the learned prior itself: prior.rho (the interpolation of eq. 28) must be null")
    settings = ControllerSettings.resolve(cfg, task, scheme_name)
    base_prior = instantiate(learned_prior_config(cfg.prior), task=task, horizon=settings.T)
    tune_seeds = list(range(cfg.seed, cfg.seed + cfg.seeds))
    confirm_seeds = list(range(ft.confirm_seed, ft.confirm_seed + cfg.seeds))
    if set(tune_seeds) & set(confirm_seeds):
        raise ValueError(f"finetune.confirm_seed={ft.confirm_seed}: the confirmation seeds overlap the tuning "
                         f"seeds {cfg.seed}..{cfg.seed + cfg.seeds - 1}")
    compared = {scheme_name: build_scheme(cfg.scheme, settings), **{name: SCHEMES[name]() for name in ft.compare}}
    evaluate = Evaluation(cfg, task, settings, compared, {"tune": tune_seeds, "confirm": confirm_seeds}, device)

    start = time.perf_counter()
    before = evaluate(base_prior)
    after, histories = {}, {}
    for loss_name in ft.losses:
        prior = copy.deepcopy(base_prior)
        tick = time.perf_counter()
        histories[loss_name] = tune(cfg, task, settings, prior, loss_name, tune_seeds, device)
        histories[loss_name]["wall_s"] = time.perf_counter() - tick
        after[loss_name] = evaluate(prior)
    wall = time.perf_counter() - start

    headline = ft.losses[0]
    result = after[headline]["tune"][scheme_name]["ood"]
    finetune = {
        "loss": headline, "losses": list(ft.losses), "through_controller": [n for n in ft.losses if n in THROUGH_CONTROLLER],
        "scheme": scheme_name, "compare": list(ft.compare), "episodes": ft.episodes, "learning_rate": ft.learning_rate,
        "max_grad_norm": ft.max_grad_norm, "tune_seeds": [tune_seeds[0], tune_seeds[-1]],
        "confirm_seeds": [confirm_seeds[0], confirm_seeds[-1]],
        **headline_keys(before["tune"], after[headline]["tune"]),
        "confirm": headline_keys(before["confirm"], after[headline]["confirm"]),
        "before": before, "after": after, "history": histories,
    }
    record = {
        "task": choices.task, "ood": True, "scheme": scheme_name, "prior": f"{choices.prior}+finetune:{headline}",
        "seeds": cfg.seeds, "seed": cfg.seed, "K": settings.K, "T": settings.T,
        "sigma_scale": settings.sigma_scale, "lam": settings.lam,
        "alpha": getattr(compared[scheme_name], "alpha", None), "rho": None,
        "progress": result["progress"], "progress_mean": result["progress_mean"],
        "progress_std": result["progress_std"], "collisions": result["collisions"],
        "ess_over_k_median": None, "reset_fraction": None, "wall_s": wall,
        "control_steps_per_s": None, "device": str(device), "backend": settings.backend,
        "version": __version__, "finetune": finetune,
    }
    record.update(run_identity(cfg), files_sha256=file_hashes([*task.source_files, *base_prior.source_files]),
                  git=git_commit(PACKAGE_DIR), code=code_identity())
    write_results(output_dir, record)  # its figure: python -m torch_proxpi.report (report/finetune.py)
    return record
