"""The FR3 task the demonstrations and the prior are built on: the app's own conf/task/fr3_obstacle.yaml."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from hydra import compose, initialize_config_module
from hydra.utils import instantiate
from omegaconf import OmegaConf

from torch_proxpi.tasks.fr3.task import FR3ObstacleTask

TASK_CONFIG = "fr3_obstacle"


def fr3_task(overrides: Sequence[str] = ()) -> tuple[FR3ObstacleTask, dict[str, Any]]:
    """(the task, its config as plain containers), composed as the app composes it (``task.x=y`` overrides)."""
    with initialize_config_module("torch_proxpi.conf", version_base="1.3"):
        cfg = compose("config", overrides=[f"task={TASK_CONFIG}", *overrides])
    return instantiate(cfg.task, _convert_="all"), OmegaConf.to_container(cfg.task, resolve=True)
