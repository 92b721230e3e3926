"""Hydra entry point of the SAC prior (``conf/prior/sac.yaml``): the committed checkpoint rolled out over the horizon."""
from __future__ import annotations

from pathlib import Path

from torch_proxpi.contract.task import Task
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.sac_checkpoint import load_actor, sac_checkpoint_path


def load_sac_prior(task: Task, horizon: int, checkpoint: str | None = None,
                   allow_task_mismatch: bool = False) -> ClosedLoopPolicyPrior:
    """checkpoint: a path, or None for the package's priors/checkpoints/<task.name>_sac.pt.

    allow_task_mismatch: load it even where the task's plant or ID world differs from its training.
    """
    dynamics = task.dynamics()
    if dynamics is None:
        raise ValueError(f"prior=sac rolls its policy out through a torch twin, which task {task.name!r} lacks")
    path = Path(checkpoint) if checkpoint is not None else sac_checkpoint_path(task.name)
    actor = load_actor(path, task.name, task.prior_parameters(), allow_task_mismatch)
    return ClosedLoopPolicyPrior(actor, dynamics, task.observation, horizon, source_files=(path,))
