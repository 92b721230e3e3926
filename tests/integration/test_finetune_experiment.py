"""+experiment=finetune end to end through the app (real MuJoCo plants, the committed SAC prior)."""
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def app(*overrides):
    return subprocess.run([sys.executable, "-m", "torch_proxpi", *overrides], capture_output=True, text=True,
                          timeout=600)


@pytest.mark.parametrize("task", ["nav2d", "reach2d"])
def test_one_run_records_prior_alone_progress_before_and_after_beside_the_schemes(tmp_path, task):
    out = tmp_path / "run"
    done = app("+experiment=finetune", f"task={task}", "seeds=2", "task.episode_steps=4", "finetune.episodes=1",
               "finetune.losses=[task_cost,distill_actions]", f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "results.json").read_text())
    ft = record["finetune"]
    for split in ("id", "ood"):
        for when in ("before", "after"):
            assert 0.0 <= ft[f"prior_alone_{split}_{when}"] <= 1.0
            assert 0.0 <= ft["confirm"][f"prior_alone_{split}_{when}"] <= 1.0
    assert ft["confirm_seeds"] == [1000, 1001] and ft["tune_seeds"] == [0, 1]
    for condition in (ft["before"], *ft["after"].values()):
        for seeds in ("tune", "confirm"):
            assert set(condition[seeds]) == {"prior_alone", "proxpi", "warmstart"}
            assert all(len(condition[seeds][who][split]["progress"]) == 2
                       for who in condition[seeds] for split in ("id", "ood"))
    assert set(ft["after"]) == {"task_cost", "distill_actions"} and ft["through_controller"] == ["task_cost"]
    assert all(len(ft["history"][loss]["loss"]) == 4 for loss in ft["losses"])
    assert all(g is not None and g > 0 for g in ft["history"]["task_cost"]["grad_norm"])
    assert record["scheme"] == "proxpi" and record["progress"] == ft["after"]["task_cost"]["tune"]["proxpi"]["ood"]["progress"]
    report = subprocess.run([sys.executable, "-m", "torch_proxpi.report", str(out)], capture_output=True, text=True,
                            timeout=300)
    assert report.returncode == 0, report.stderr
    assert (out / "finetune.png").stat().st_size > 0 and (out / "finetune.pdf").stat().st_size > 0
    assert "`finetune.png`" in (out / "report.md").read_text()
    # The same configuration again is found finished (resume), not rerun.
    again = app("+experiment=finetune", f"task={task}", "seeds=2", "task.episode_steps=4", "finetune.episodes=1",
                "finetune.losses=[task_cost,distill_actions]", f"hydra.run.dir={out}")
    assert again.returncode == 0 and "skipped" in again.stdout


def test_overlapping_confirmation_seeds_are_refused(tmp_path):
    done = app("+experiment=finetune", "seeds=2", "finetune.confirm_seed=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and "overlap the tuning seeds" in done.stderr

