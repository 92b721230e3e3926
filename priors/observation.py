"""Which of a task's methods makes a policy prior's input (a checkpoint records the name it was trained with)."""
from __future__ import annotations

from torch_proxpi.contract.task import Task

OBSERVATIONS = ("observation", "obstacle_observation")


def policy_observation(task: Task, name: str):
    """The task's observation method ``name``: (state, scene) -> obs."""
    if name not in OBSERVATIONS or not callable(getattr(task, name, None)):
        raise ValueError(f"observation={name!r}: expected one of {list(OBSERVATIONS)} that task {task.name!r} has")
    return getattr(task, name)
