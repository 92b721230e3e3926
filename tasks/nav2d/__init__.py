"""2D navigation with a Summit-XLS-sized holonomic base."""
from torch_proxpi.tasks.nav2d.task import Nav2DTask

__all__ = ["Nav2DTask"]
