"""torch-proxpi: MPPI guided by learned priors, with the prior entering only through the cost (ProxPI).

    from torch_proxpi import MPPI, schemes, theory
"""
import os
import sys
from importlib import import_module


def headless_linux(platform: str, environ) -> bool:
    """Linux with neither an X nor a Wayland display: MuJoCo's default (GLFW) cannot open a context there.
    macOS and Windows have no EGL, and render through their own default without a DISPLAY."""
    return platform.startswith("linux") and not environ.get("DISPLAY") and not environ.get("WAYLAND_DISPLAY")


# MuJoCo picks its OpenGL backend once, when it is first imported: on headless Linux offscreen EGL is
# the one that works (renders and videos); a user's own MUJOCO_GL always wins.
if headless_linux(sys.platform, os.environ):
    os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
__all__ = ["MPPI", "PriorPlan", "schemes", "theory", "__version__"]

_LAZY = {"MPPI": "torch_proxpi.mppi", "PriorPlan": "torch_proxpi.prior_plan"}


def __getattr__(name: str):
    # Lazy so that `import torch_proxpi.tasks` (a MuJoCo plant, a training script) stays light.
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    if name in ("schemes", "theory"):
        return import_module(f"torch_proxpi.{name}")
    raise AttributeError(f"module 'torch_proxpi' has no attribute {name!r}")
