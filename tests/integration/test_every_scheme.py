"""All eight schemes of Table II end to end through the app: one short OOD multirun per low-DoF task."""
import json
import subprocess
import sys

import pytest

from torch_proxpi.schemes import SCHEMES

pytestmark = pytest.mark.integration


@pytest.mark.parametrize("task", ["nav2d", "reach2d"])
def test_every_scheme_runs_through_the_app_and_writes_sane_results(tmp_path, task):
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "-m", f"task={task}", "task.ood=true",
                           f"scheme={','.join(SCHEMES)}", "seeds=2", "task.episode_steps=6", "show_progress=false",
                           "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}"],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    records = {r["scheme"]: r for r in (json.loads(p.read_text()) for p in tmp_path.rglob("results.json"))}
    assert sorted(records) == sorted(SCHEMES)
    for scheme, record in records.items():
        assert len(record["progress"]) == 2 and all(0.0 <= p <= 1.0 for p in record["progress"]), scheme
        assert record["prior"] == (None if scheme == "vanilla" else "sac"), scheme
        assert record["controller_s"] > 0 and record["config"]["choices"]["scheme"] == scheme
    assert records["residual_mppi"]["reset_fraction"] is not None  # it scored the prior's plan too
