"""The contract between the controller, the platforms (tasks/, hardware/) and the priors (priors/).

task.py: Scene, EpisodeTrace, Dynamics, PlanningModel, Env, Task; prior.py: the Prior protocol;
planning.py: the torch twin as a planning model and the rollout input checks; parameters.py: what a
learned prior depends on, checked against the task it is loaded on. Everything above imports these;
this package imports nothing above the core library.
"""
from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import CostFn, Dynamics, Env, EpisodeTrace, PlanningModel, Scene, Task

__all__ = ["CostFn", "Dynamics", "EpisodeTrace", "Env", "PlanningModel", "Prior", "Scene", "Task"]
