"""The results.json record of one run (docs/design.md, Contracts)."""
from __future__ import annotations

import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from torch_proxpi import __version__
from torch_proxpi.app.runner import EpisodeLog
from torch_proxpi.app.settings import ControllerSettings
from torch_proxpi.app.statistics import episode_statistics, throughput
from torch_proxpi.schemes import Scheme


def results_record(cfg: DictConfig, settings: ControllerSettings, scheme: Scheme, uses_prior: bool, log: EpisodeLog,
                   arrays: dict[str, np.ndarray], wall: float, steps: int, device: torch.device) -> dict:
    """The results.json record of docs/design.md, Contracts, plus seed, backend, ESS quartiles and timing."""
    choices = HydraConfig.get().runtime.choices
    steps_run = int(log.states.shape[1] - 1)  # fewer than ``steps`` when the plant stopped early
    return {
        "task": choices.task, "ood": bool(cfg.task.ood), "scheme": choices.scheme,
        "prior": choices.prior if uses_prior else None, "seeds": cfg.seeds, "seed": cfg.seed,
        "K": settings.K, "T": settings.T, "sigma_scale": settings.sigma_scale,
        "lam": settings.lam, "alpha": getattr(scheme, "alpha", None), "rho": cfg.prior.get("rho"),
        "requery_every": cfg.prior.get("requery_every", 1) if uses_prior else None,
        **episode_statistics(arrays),
        "wall_s": wall, "controller_s": log.timing["controller"], "diagnostics_s": log.timing["diagnostics"],
        "plant_s": log.timing["plant"], **throughput(cfg.seeds * steps_run, wall, log.timing["controller"]),
        "device": str(device), "backend": settings.backend, "version": __version__,
        **({"plant_info": log.plant_info} if log.plant_info else {}),
        # A plant that ended the episodes early (a robot's safety stop): its reason, and the steps that ran.
        "stopped": log.stopped, "steps_run": steps_run, "steps": steps,
        **({"task_info": log.task_info} if log.task_info else {}),
    }
