"""The paper's central claim in small: under the unseen obstacle warm-start collides, ProxPI reaches."""
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def run(tmp_path, task, scheme):
    out = tmp_path / f"{task}_{scheme}"
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", f"task={task}", "task.ood=true", f"scheme={scheme}",
                           "seeds=6", "show_progress=false", f"hydra.run.dir={out}"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads((out / "results.json").read_text())


@pytest.mark.parametrize("task", ["nav2d", "reach2d"])
def test_warm_start_collides_where_proxpi_reaches(tmp_path, task):
    warm, prox = run(tmp_path, task, "warmstart"), run(tmp_path, task, "proxpi")
    assert warm["collisions"] == 6 and warm["progress_mean"] == 0.0
    assert prox["collisions"] == 0 and min(prox["progress"]) > 0.9
