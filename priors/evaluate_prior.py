"""Score a trained SAC prior alone (no MPPI) in the ID and OOD worlds and print the numbers as JSON.

    python -m torch_proxpi.priors.evaluate_prior task=nav2d seeds=20
"""
from __future__ import annotations

import json
from pathlib import Path

import hydra
import torch
from hydra.utils import instantiate, to_absolute_path
from omegaconf import DictConfig

from torch_proxpi.priors.checkpoint import load_actor, sac_checkpoint_path
from torch_proxpi.priors.prior_only import evaluate_both_worlds
from torch_proxpi.tasks.base import Task


@hydra.main(version_base=None, config_path="pkg://torch_proxpi.conf.train_sac", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    torch.set_num_threads(cfg.torch_threads)
    task: Task = instantiate(cfg.task.env)
    path = Path(to_absolute_path(cfg.checkpoint)) if cfg.checkpoint is not None else sac_checkpoint_path(task.name)
    actor = load_actor(path, expected_task=task.name)
    print(json.dumps({"task": task.name, "checkpoint": str(path), **evaluate_both_worlds(task, actor, cfg.first_seed, cfg.seeds)}))


if __name__ == "__main__":
    main()
