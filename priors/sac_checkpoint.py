"""The SAC prior's checkpoint: a small `.pt` holding everything inference needs, and where to find it.

Layout (loaded with ``weights_only=True``, so no pickled code runs):
    format        CHECKPOINT_FORMAT
    architecture  {"obs_dim", "net_arch", "activation"}
    action_low, action_high   [nu] float32
    state_dict    the actor's parameters
    obs_spec      {"task": name, "obs_dim": n} - which Task.observation the actor expects
    task_parameters  Task.prior_parameters() of the task it was trained on (plant and ID world)
    metadata      free-form provenance (training config, timesteps, evaluation scores)
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from torch_proxpi.contract.parameters import check_task_match
from torch_proxpi.priors.checkpoint import CHECKPOINT_DIR, read_checkpoint
from torch_proxpi.priors.tanh_gaussian_actor import TanhGaussianActor

CHECKPOINT_FORMAT = "torch_proxpi.tanh_gaussian_actor.v1"


def training_command(task_name: str) -> str:
    return f"python -m torch_proxpi.priors.train_sac task={task_name}"


def sac_checkpoint_path(task_name: str) -> Path:
    """The committed checkpoint of a task's SAC prior: priors/checkpoints/<task>_sac.pt."""
    path = CHECKPOINT_DIR / f"{task_name}_sac.pt"
    if not path.is_file():
        raise FileNotFoundError(
            f"no SAC prior checkpoint for task {task_name!r} at {path}; train it with: {training_command(task_name)}"
        )
    return path


def save_actor(path: str | Path, actor: TanhGaussianActor, task_name: str, metadata: dict[str, Any],
               task_parameters: dict[str, Any] | None = None) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "architecture": {"obs_dim": actor.obs_dim, "net_arch": actor.net_arch, "activation": actor.activation},
        "action_low": actor.action_low.detach().cpu().float(),
        "action_high": actor.action_high.detach().cpu().float(),
        "state_dict": {name: value.detach().cpu().float() for name, value in actor.state_dict().items()},
        "obs_spec": {"task": task_name, "obs_dim": actor.obs_dim},
        "task_parameters": task_parameters,
        "metadata": metadata,
    }
    torch.save(payload, path)
    return path


def load_actor(path: str | Path, expected_task: str | None = None, task_parameters: dict[str, Any] | None = None,
               allow_task_mismatch: bool = False) -> TanhGaussianActor:
    """Rebuild the actor from a checkpoint.

    expected_task guards against another task's observation layout; task_parameters (the task's
    ``prior_parameters()``) against a plant or ID world other than the one it was trained on.
    """
    path = Path(path)
    retrain = training_command(expected_task) if expected_task else None
    payload = read_checkpoint(path, CHECKPOINT_FORMAT, "SAC prior", retrain)
    task_name = payload["obs_spec"]["task"]
    if expected_task is not None and task_name != expected_task:
        raise ValueError(f"{path} holds a prior for task {task_name!r}, expected {expected_task!r}")
    check_task_match(str(path), payload.get("task_parameters"), task_parameters, training_command(task_name),
                     allow_task_mismatch)
    architecture = payload["architecture"]
    actor = TanhGaussianActor(
        obs_dim=architecture["obs_dim"],
        action_low=payload["action_low"],
        action_high=payload["action_high"],
        net_arch=architecture["net_arch"],
        activation=architecture["activation"],
    )
    actor.load_state_dict(payload["state_dict"])
    return actor

