"""Pictures of recorded episodes: render=true writes a video, the report draws Fig. 2's renders, and a
machine that cannot render says why and goes on."""
import json
import subprocess
import sys

import mujoco
import pytest

from torch_proxpi.app.render import EpisodeRenderer, RenderUnavailable
from torch_proxpi.tasks.nav2d import Nav2DTask

pytestmark = pytest.mark.integration


def can_render() -> bool:
    try:
        EpisodeRenderer(Nav2DTask(), 0, ood=True).close()
    except RenderUnavailable:
        return False
    return True


def test_render_true_writes_a_video_and_the_report_renders_the_terminal_configuration(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "task=reach2d", "task.ood=true", "scheme=warmstart",
                           "seeds=1", "task.episode_steps=20", "show_progress=false", "render=true",
                           f"hydra.run.dir={out}"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads((out / "results.json").read_text())["seeds"] == 1
    report = subprocess.run([sys.executable, "-m", "torch_proxpi.report", str(out)], capture_output=True, text=True,
                            timeout=600)
    assert report.returncode == 0, report.stderr[-2000:]
    if not can_render():
        assert "render: no video" in done.stdout and "not drawn" in report.stdout
        pytest.skip("no offscreen OpenGL here: checked that the run and the report went on")
    import imageio_ffmpeg

    frames = imageio_ffmpeg.read_frames(str(out / "seed0.mp4"))
    meta = next(frames)
    assert meta["size"] == (480, 360) and sum(1 for _ in frames) == 21  # reset and 20 steps at 20 fps
    assert (out / "renders_reach2d_ood.png").stat().st_size > 10_000


def test_without_an_opengl_context_rendering_names_the_fix(monkeypatch):
    def no_context(*args, **kwargs):
        raise mujoco.FatalError("gladLoadGL error")

    monkeypatch.setattr(mujoco, "Renderer", no_context)
    with pytest.raises(RenderUnavailable, match="MUJOCO_GL=egl"):
        EpisodeRenderer(Nav2DTask(), 0, ood=False)
