"""The app end to end: `python -m torch_proxpi` on real MuJoCo with the committed SAC priors."""
import json
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.integration

SHORT = ["seeds=2", "task.episode_steps=30", "show_progress=false"]


def app(*overrides, cwd=None):
    return subprocess.run([sys.executable, "-m", "torch_proxpi", *overrides], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def test_a_run_writes_results_and_diagnostics(tmp_path):
    out = tmp_path / "run"
    done = app("task=nav2d", "scheme=proxpi", *SHORT, f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "results.json").read_text())
    assert record["task"] == "nav2d" and record["scheme"] == "proxpi" and record["alpha"] == 2.0
    assert len(record["progress"]) == 2 and record["K"] == 64 and record["T"] == 20
    assert 0.0 < record["ess_over_k_median"] <= 1.0 and 0.0 <= record["reset_fraction"] <= 1.0
    with np.load(out / "diagnostics.npz") as diagnostics:
        assert diagnostics["ess_over_k"].shape == (30, 2)
        assert diagnostics["positions"].shape == (2, 31, 2)


def test_a_finished_run_is_skipped_when_started_again(tmp_path):
    out = tmp_path / "run"
    assert app("task=reach2d", "scheme=vanilla", *SHORT, f"hydra.run.dir={out}").returncode == 0
    again = app("task=reach2d", "scheme=vanilla", *SHORT, f"hydra.run.dir={out}")
    assert again.returncode == 0 and "skipped" in again.stdout


@pytest.mark.parametrize("override, message", [
    ("task=moon", "Could not find 'task/moon'"),
    ("scheme=greedy", "Could not find 'scheme/greedy'"),
    ("controller.samples=3", "controller.samples"),
    ("seeds=0", "seeds must be >= 1, got 0"),
    ("prior.checkpoint=/nonexistent/nav2d_sac.pt", "python -m torch_proxpi.priors.train_sac task=nav2d"),
])
def test_bad_input_is_a_short_error_and_no_results(tmp_path, override, message):
    out = tmp_path / "run"
    done = app(override, *[s for s in SHORT if not s.startswith(override.split("=")[0])], f"hydra.run.dir={out}")
    assert done.returncode != 0
    assert message in done.stderr + done.stdout
    assert not (out / "results.json").exists()


def test_an_output_dir_that_cannot_be_written_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    done = app(*SHORT, f"hydra.run.dir={blocker}/run")
    assert done.returncode != 0
    assert "run" in done.stderr and "Traceback" not in done.stderr
