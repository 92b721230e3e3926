"""Eq. 28 through the app: prior.reference picks the reading of the reference plan, and it reaches the controller."""
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def interpolated_run(run_dir, reading):
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "task=nav2d", "task.ood=true", "scheme=warmstart",
                           "prior.rho=0.5", f"prior.reference={reading}", "prior.reference_iterations=2", "seeds=2",
                           "task.episode_steps=4", "show_progress=false", f"hydra.run.dir={run_dir}"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads((run_dir / "results.json").read_text())


def test_the_two_readings_of_the_reference_give_different_priors(tmp_path):
    carried, fresh = (interpolated_run(tmp_path / reading, reading) for reading in ("carried", "fresh"))
    assert carried["config"]["prior"]["reference"] == "carried" and fresh["config"]["prior"]["reference"] == "fresh"
    assert carried["rho"] == fresh["rho"] == 0.5
    # The first replan is the same (both solve from the zero nominal); later ones differ in the carried plan.
    assert carried["progress"] != fresh["progress"] or carried["reset_fraction"] != fresh["reset_fraction"]
