"""Score a trained SAC prior alone (no MPPI) in the ID and OOD worlds and print the numbers as JSON.

    python -m torch_proxpi.priors.evaluate_prior task=nav2d seeds=20

The task is the app's own conf/task/<name>.yaml, so the prior is scored on the plant the app runs.
"""
from __future__ import annotations

import json

import hydra
import torch
from hydra.utils import instantiate, to_absolute_path
from omegaconf import DictConfig

from torch_proxpi.contract.task import Task
from torch_proxpi.priors.prior_only import evaluate_both_worlds
from torch_proxpi.priors.sac_prior import load_sac_prior


@hydra.main(version_base=None, config_path="pkg://torch_proxpi.conf", config_name="evaluate_prior")
def main(cfg: DictConfig) -> None:
    torch.set_num_threads(cfg.torch_threads)
    task: Task = instantiate(cfg.task, _convert_="all")
    checkpoint = to_absolute_path(cfg.checkpoint) if cfg.checkpoint is not None else None
    try:
        prior = load_sac_prior(task, horizon=1, checkpoint=checkpoint, allow_task_mismatch=cfg.allow_task_mismatch)
    except (ValueError, FileNotFoundError) as error:
        raise SystemExit(f"error: {error}") from None
    scores = evaluate_both_worlds(task, prior, cfg.first_seed, cfg.seeds)
    print(json.dumps({"task": task.name, "checkpoint": str(prior.source_files[0]), **scores}))


if __name__ == "__main__":
    main()
