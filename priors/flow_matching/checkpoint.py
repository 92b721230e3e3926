"""The flow prior's checkpoint: a small `.pt` with the network, its normalisation and provenance.

Layout (loaded with ``weights_only=True``, so no pickled code runs):
    format        CHECKPOINT_FORMAT
    architecture  PlanFlow's constructor arguments
    state_dict    parameters and normalisation buffers
    task_config   the task config (conf/task/fr3_obstacle.yaml) the demonstrations were drawn from
    metadata      commands, data size, training wall time, torch version
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from torch_proxpi.priors.flow_matching.model import PlanFlow

CHECKPOINT_FORMAT = "torch_proxpi.fr3_plan_flow.v1"
CHECKPOINT_DIR = Path(__file__).resolve().parent.parent / "checkpoints"
DEFAULT_CHECKPOINT = CHECKPOINT_DIR / "fr3_flow.pt"
# the scenario, reach profile and control period shape the demonstrations; a prior trained on other
# values answers for another distribution
TRAINED_ON_KEYS = ("control_dt", "scenario", "reach")
TRAINING_COMMAND = ("python -m torch_proxpi.priors.flow_matching.demos && "
                    "python -m torch_proxpi.priors.flow_matching.train")


def save_flow(path: str | Path, flow: PlanFlow, task_config: dict[str, Any], metadata: dict[str, Any]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": CHECKPOINT_FORMAT, "architecture": flow.architecture,
                "state_dict": {k: v.detach().cpu().float() for k, v in flow.state_dict().items()},
                "task_config": task_config, "metadata": metadata}, path)
    return path


def load_flow(path: str | Path | None = None, task_config: dict[str, Any] | None = None) -> tuple[PlanFlow, dict]:
    """(flow, checkpoint payload); with ``task_config``, keys the prior was trained on must match it."""
    path = Path(path) if path is not None else DEFAULT_CHECKPOINT
    if not path.is_file():
        raise FileNotFoundError(f"no FR3 flow prior checkpoint at {path}; train one with: {TRAINING_COMMAND}")
    payload = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise ValueError(f"{path} has format {found!r}, expected {CHECKPOINT_FORMAT!r}")
    if task_config is not None:
        check_trained_on(payload["task_config"], task_config, path)
    flow = PlanFlow(**payload["architecture"])
    flow.load_state_dict(payload["state_dict"])
    return flow, payload


def check_trained_on(trained: dict[str, Any], current: dict[str, Any], path: Path) -> None:
    differ = [k for k in TRAINED_ON_KEYS if trained.get(k) != current.get(k)]
    if differ:
        detail = "; ".join(f"{k}: trained {trained.get(k)!r}, now {current.get(k)!r}" for k in differ)
        raise ValueError(f"{path} was trained on another FR3 task config ({detail}); retrain it with: "
                         f"{TRAINING_COMMAND}, or restore those keys")
