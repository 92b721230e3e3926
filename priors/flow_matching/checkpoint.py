"""The flow prior's checkpoint: a small `.pt` with the network, its normalisation and provenance.

Layout (loaded with ``weights_only=True``, so no pickled code runs):
    format           CHECKPOINT_FORMAT
    architecture     PlanFlow's constructor arguments
    state_dict       parameters and normalisation buffers
    task_parameters  Task.prior_parameters() of the task the demonstrations were drawn from (checked on load)
    task_config      that task's whole config (conf/task/fr3_obstacle.yaml as composed)
    metadata         commands, data size, training wall time, torch version
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from torch_proxpi.contract.parameters import check_task_match
from torch_proxpi.priors.checkpoint import CHECKPOINT_DIR, read_checkpoint
from torch_proxpi.priors.flow_matching.model import PlanFlow

CHECKPOINT_FORMAT = "torch_proxpi.fr3_plan_flow.v1"
DEFAULT_CHECKPOINT = CHECKPOINT_DIR / "fr3_flow.pt"
TRAINING_COMMAND = ("python -m torch_proxpi.priors.flow_matching.demos && "
                    "python -m torch_proxpi.priors.flow_matching.train")


def save_flow(path: str | Path, flow: PlanFlow, task_parameters: dict[str, Any], task_config: dict[str, Any],
              metadata: dict[str, Any]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": CHECKPOINT_FORMAT, "architecture": flow.architecture,
                "state_dict": {k: v.detach().cpu().float() for k, v in flow.state_dict().items()},
                "task_parameters": task_parameters, "task_config": task_config, "metadata": metadata}, path)
    return path


def load_flow(path: str | Path | None = None, task_parameters: dict[str, Any] | None = None,
              allow_task_mismatch: bool = False) -> tuple[PlanFlow, dict]:
    """(flow, checkpoint payload); with ``task_parameters``, a checkpoint trained on others is refused."""
    path = Path(path) if path is not None else DEFAULT_CHECKPOINT
    payload = read_checkpoint(path, CHECKPOINT_FORMAT, "FR3 flow prior", TRAINING_COMMAND)
    check_task_match(str(path), payload.get("task_parameters"), task_parameters, TRAINING_COMMAND, allow_task_mismatch)
    flow = PlanFlow(**payload["architecture"])
    flow.load_state_dict(payload["state_dict"])
    return flow, payload
