"""Importing the package picks MuJoCo's EGL backend on headless Linux only (macOS and Windows have no EGL)."""
import os
import subprocess
import sys

import pytest

from torch_proxpi import headless_linux


@pytest.mark.parametrize("platform, environ, expected", [
    ("linux", {}, True),
    ("linux", {"DISPLAY": ":0"}, False),
    ("linux", {"WAYLAND_DISPLAY": "wayland-0"}, False),
    ("darwin", {}, False),
    ("win32", {}, False),
])
def test_only_linux_without_any_display_is_headless(platform, environ, expected):
    assert headless_linux(platform, environ) is expected


def mujoco_gl_after_import(**env) -> str:
    base = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL")}
    code = "import os, torch_proxpi; print(os.environ.get('MUJOCO_GL', 'unset'))"
    return subprocess.run([sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True,
                          check=True).stdout.strip()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the import's own platform is what is checked")
def test_the_import_sets_egl_only_without_a_display_and_never_over_the_users_choice():
    assert mujoco_gl_after_import() == "egl"
    assert mujoco_gl_after_import(WAYLAND_DISPLAY="wayland-0") == "unset"
    assert mujoco_gl_after_import(DISPLAY=":0") == "unset"
    assert mujoco_gl_after_import(MUJOCO_GL="osmesa") == "osmesa"
