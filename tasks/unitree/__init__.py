"""The Unitree Go2 and G1 (29 DoF) as position-PD robots, with the PD their learned locomotion policies were trained with."""
from torch_proxpi.tasks.unitree.model import (
    PLANNING_PHYSICS,
    PLANT_PHYSICS,
    QPOS_OFFSET,
    STATE_SPEC,
    RobotPhysics,
    RobotModel,
    apply_physics,
    robot_model,
    robot_spec,
)
from torch_proxpi.tasks.unitree.robots import G1, GO2, ROBOTS, JointGains, UnitreeRobot, robot_named

__all__ = [
    "G1",
    "GO2",
    "PLANNING_PHYSICS",
    "PLANT_PHYSICS",
    "QPOS_OFFSET",
    "ROBOTS",
    "STATE_SPEC",
    "JointGains",
    "RobotPhysics",
    "RobotModel",
    "UnitreeRobot",
    "apply_physics",
    "robot_model",
    "robot_named",
    "robot_spec",
]
