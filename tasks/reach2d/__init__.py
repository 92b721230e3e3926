"""2D reaching with a torque-driven planar 3-DoF arm."""
from torch_proxpi.tasks.reach2d.task import Reach2DTask

__all__ = ["Reach2DTask"]
