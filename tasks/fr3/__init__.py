"""The Franka FR3 obstacle reach (``task=fr3_obstacle``): a 6-DoF end-effector pose command, joint-position
targets tracked by the model's position actuators, and in OOD a sphere across the direct reach."""
from torch_proxpi.tasks.fr3.task import FR3ObstacleTask, PoseScene

__all__ = ["FR3ObstacleTask", "PoseScene"]
