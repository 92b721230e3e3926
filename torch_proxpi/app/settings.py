"""The controller settings of one run, resolved once from the config, the task and the scheme's name.

``controller.lam`` is a number or the task's Table I mapping ``{default: x, <scheme>: y}`` and the task's
sigma is one number or one per action dimension; everything after this point (the controller, the
reference of eq. 28, the adaptive scheme's tolerance, the diagnostics, the fine-tuning experiment, the
results record) reads the resolved values here instead of the raw config.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Optional

import torch
from omegaconf import DictConfig, OmegaConf

from torch_proxpi.contract.task import Task, temperature_for


@dataclass(frozen=True)
class ControllerSettings:
    """scheme: the scheme's config name. K, T: samples and horizon. task_sigma: the task's noise std (Table I;
    [nu] or a scalar tensor); sigma_scale multiplies it into ``sigma``. lam: this scheme's temperature;
    common_lam: the task's vanilla temperature, under which every scheme's samples are also weighted
    (Sec. IV-H) and at which the eq. 28 reference plans. noise, knots, backend: controller.noise / .knots /
    .backend (the rollout backend of the planning model). compile: controller.compile (torch.compile the
    update and the cost)."""

    scheme: str
    K: int
    T: int
    task_sigma: torch.Tensor
    sigma_scale: float
    lam: float
    common_lam: float
    noise: str
    knots: Optional[int]
    backend: str
    compile: bool = False
    lam_config: Any = field(default=None, repr=False)  # controller.lam as configured, for other schemes

    @classmethod
    def resolve(cls, cfg: DictConfig, task: Task, scheme: str) -> "ControllerSettings":
        c = cfg.controller
        return cls(scheme=scheme, K=int(c.K), T=int(c.T),
                   task_sigma=torch.as_tensor(cfg.task.controller_defaults.sigma, dtype=torch.get_default_dtype()),
                   sigma_scale=float(c.sigma_scale), lam=temperature_for(c.lam, scheme),
                   common_lam=task.lam_for("vanilla"), noise=c.noise, knots=c.knots, backend=c.backend,
                   compile=bool(c.get("compile", False)),
                   lam_config=OmegaConf.to_container(c.lam) if OmegaConf.is_config(c.lam) else c.lam)

    @property
    def sigma(self) -> torch.Tensor:
        return self.task_sigma * self.sigma_scale

    def for_scheme(self, scheme: str) -> "ControllerSettings":
        """The same controller for another scheme, at that scheme's temperature (a compared scheme)."""
        return dataclasses.replace(self, scheme=scheme, lam=temperature_for(self.lam_config, scheme))

    def reference(self, samples: int) -> "ControllerSettings":
        """The eq. 28 reference: vanilla MPPI at the task's own sigma and vanilla temperature, ``samples`` rollouts."""
        return dataclasses.replace(self, scheme="vanilla", K=int(samples), sigma_scale=1.0, lam=self.common_lam)
