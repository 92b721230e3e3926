"""Every scheme of Table II end to end through the app: one full-length OOD multirun per low-DoF task, and the
split the paper reports: the schemes that re-centre on the obstacle-unaware prior collide, the ones that keep
their own nominal reach the goal.

Measured here (seeds 0-1, 100 steps): warmstart, blend and residual_mppi collide on both seeds of both tasks;
the others reach progress 0.91-0.999 (nav2d; lowest seed 0.82, mixture_elite) and 0.92-0.99 (reach2d; lowest
seed 0.86, proxpi_adaptive) with no collision. The threshold 0.6 leaves that margin."""
import json
import subprocess
import sys

import pytest

from torch_proxpi.schemes import SCHEMES

pytestmark = pytest.mark.integration

RECENTRED = {"warmstart", "blend", "residual_mppi"}  # sample around (or pull the nominal onto) the prior's plan
REACHES = 0.6


@pytest.mark.parametrize("task", ["nav2d", "reach2d"])
def test_every_scheme_runs_through_the_app_and_the_recentred_ones_collide(tmp_path, task):
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "-m", f"task={task}", "task.ood=true",
                           f"scheme={','.join(SCHEMES)}", "seeds=2", "show_progress=false",
                           "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}"],
                          capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr[-3000:]
    records = {r["scheme"]: r for r in (json.loads(p.read_text()) for p in tmp_path.rglob("results.json"))}
    assert sorted(records) == sorted(SCHEMES)
    for scheme, record in records.items():
        if scheme in RECENTRED:
            assert record["collisions"] == 2, (scheme, record["progress"])
        else:
            assert record["collisions"] == 0 and min(record["progress"]) > REACHES, (scheme, record["progress"])
        assert record["prior"] == (None if scheme == "vanilla" else "sac"), scheme
        assert record["controller_s"] > 0 and record["config"]["choices"]["scheme"] == scheme
    assert records["residual_mppi"]["reset_fraction"] is not None  # it scored the prior's plan too
