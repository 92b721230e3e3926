"""One place resolves lambda and sigma for a run: the task's Table I under the config's overrides."""
import torch
from omegaconf import OmegaConf

from torch_proxpi.app.settings import ControllerSettings
from torch_proxpi.tasks.nav2d import Nav2DTask

GO2_LAM = {"default": 10.0, "proxpi": 2.0}  # Table I: the Go2's ProxPI has its own temperature


def config(lam, sigma=(0.1, 0.2, 0.3), sigma_scale=2.0):
    return OmegaConf.create({
        "task": {"controller_defaults": {"sigma": list(sigma)}},
        "controller": {"K": 16, "T": 5, "sigma_scale": sigma_scale, "lam": lam, "noise": "gaussian", "knots": None,
                       "backend": "torch"}})


def test_a_per_scheme_temperature_is_resolved_for_the_run_scheme_and_for_a_compared_one():
    task = Nav2DTask(controller_defaults={"lam": GO2_LAM})
    settings = ControllerSettings.resolve(config(GO2_LAM), task, "proxpi")
    assert settings.lam == 2.0 and settings.common_lam == 10.0
    assert settings.for_scheme("warmstart").lam == 10.0 and settings.for_scheme("proxpi").lam == 2.0
    assert (settings.K, settings.T, settings.backend) == (16, 5, "torch")


def test_sigma_is_the_task_sigma_scaled_and_the_reference_plans_at_the_task_own_sigma_and_vanilla_lambda():
    task = Nav2DTask(controller_defaults={"lam": 0.1})
    settings = ControllerSettings.resolve(config(0.5), task, "proxpi")
    assert torch.allclose(settings.sigma, torch.tensor([0.2, 0.4, 0.6]))
    reference = settings.reference(samples=8)
    assert reference.K == 8 and reference.lam == 0.1 and reference.scheme == "vanilla"
    assert torch.allclose(reference.sigma, torch.tensor([0.1, 0.2, 0.3]))
    assert settings.lam == 0.5  # the run's own controller.lam, not the task's
