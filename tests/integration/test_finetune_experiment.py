"""+experiment=finetune end to end through the app (real MuJoCo plants, the committed SAC prior)."""
import csv
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration

TINY = ("+experiment=finetune", "task=nav2d", "seeds=2", "task.episode_steps=6", "finetune.iterations=2",
        "finetune.eval_every=1", "finetune.rehearsal=0.3", "finetune.loss=distill_nominal",
        "finetune.learning_rate=3e-3", "threads=1")


def app(*overrides):
    return subprocess.run([sys.executable, "-m", "torch_proxpi", *overrides], capture_output=True, text=True,
                          timeout=600)


def test_a_tiny_run_writes_the_learning_curve_and_before_after_keys_and_the_loss_falls(tmp_path):
    out = tmp_path / "run"
    done = app(*TINY, f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "results.json").read_text())
    ft = record["finetune"]
    for split in ("id", "ood"):
        for when in ("before", "after"):
            assert 0.0 <= ft[f"prior_alone_{split}_{when}"] <= 1.0
            assert 0.0 <= ft["tune"][f"prior_alone_{split}_{when}"] <= 1.0
    assert ft["confirm_seeds"] == [1000, 1001] and ft["tune_seeds"] == [0, 1]
    assert ft["prior_alone_ood_before"] == ft["before"]["confirm"]["prior_alone"]["ood"]["progress_mean"]
    for condition in (ft["before"], ft["after"]):
        for seeds in ("tune", "confirm"):
            assert set(condition[seeds]) == {"prior_alone", "proxpi", "warmstart"}
    with (out / "learning_curve.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(row["iteration"]) for row in rows] == [0, 1, 2]
    assert all(row["prior_alone_ood"] != "" and row["proxpi_ood"] != "" for row in rows)
    # Distillation onto the controller's improved plans: the prior moves towards its teacher.
    assert float(rows[2]["loss"]) < float(rows[1]["loss"])
    assert float(rows[1]["loss_rehearsal"]) > 0
    report = subprocess.run([sys.executable, "-m", "torch_proxpi.report", str(out)], capture_output=True, text=True,
                            timeout=300)
    assert report.returncode == 0, report.stderr
    assert (out / "finetune.png").stat().st_size > 0 and "`finetune.png`" in (out / "report.md").read_text()
    # The same configuration again is found finished, not rerun.
    again = app(*TINY, f"hydra.run.dir={out}")
    assert again.returncode == 0 and "skipped" in again.stdout


def test_overlapping_confirmation_seeds_are_refused(tmp_path):
    done = app("+experiment=finetune", "seeds=2", "finetune.confirm_seed=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and "overlap the tuning seeds" in done.stderr
