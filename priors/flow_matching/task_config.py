"""The FR3 task config the demonstrations and the prior are built from (conf/task/fr3_obstacle.yaml)."""
from __future__ import annotations

from importlib.resources import files
from typing import Any

from omegaconf import OmegaConf

TASK_CONFIG = "fr3_obstacle"


def load_task_config(name: str = TASK_CONFIG) -> dict[str, Any]:
    """The task config as plain containers (what a checkpoint stores)."""
    text = files("torch_proxpi.conf").joinpath("task", f"{name}.yaml").read_text()
    return OmegaConf.to_container(OmegaConf.create(text), resolve=True)
