"""+experiment=finetune end to end through the app (real MuJoCo plants, the committed SAC prior)."""
import csv
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration

TINY = ("+experiment=finetune", "task=nav2d", "seeds=2", "task.episode_steps=6", "finetune.iterations=2",
        "finetune.eval_every=1", "finetune.rehearsal=0.3", "finetune.loss=distill_nominal",
        "finetune.learning_rate=3e-3", "finetune.fresh_placements=false", "finetune.prior_executes=0",
        "finetune.replay_steps=0", "threads=1")  # the loop's mechanics: the same two seeds, the controller executing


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


def test_the_weighted_objective_loss_tunes_the_prior_through_the_app_and_its_loss_falls(tmp_path):
    """The twin-free loss (sum_k w_k J_k) through +experiment=finetune on nav2d: three OOD episodes on the same
    two seeds. Measured here: its mean loss per episode 39.0 -> 30.6 -> 29.9, and the prior alone, which hits
    the unseen obstacle before tuning (OOD progress 0.0), reaches 0.207 after (it forgets the ID world:
    0.98 -> 0.21, the cost of tuning online on OOD episodes only)."""
    out = tmp_path / "run"
    done = app("+experiment=finetune", "task=nav2d", "seeds=2", "task.episode_steps=30", "finetune.iterations=3",
               "finetune.eval_every=3", "finetune.loss=weighted_objective", "finetune.learning_rate=1e-2",
               "finetune.compare=[]", "finetune.fresh_placements=false", "finetune.prior_executes=0",
               "finetune.replay_steps=0", "finetune.rehearsal=0", f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    ft = json.loads((out / "results.json").read_text())["finetune"]
    assert ft["through_controller"] is True
    curve = ft["curve"]
    assert all(row["grad_norm"] > 0 for row in curve[1:])  # the gradient reached the prior
    assert curve[3]["loss"] < 0.9 * curve[1]["loss"], [row["loss"] for row in curve[1:]]
    assert ft["tune"]["prior_alone_ood_after"] > ft["tune"]["prior_alone_ood_before"] + 0.1


def test_overlapping_confirmation_seeds_are_refused(tmp_path):
    done = app("+experiment=finetune", "seeds=2", "finetune.confirm_seed=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and "overlap the tuning seeds" in done.stderr


def test_fresh_placements_that_would_reach_the_held_out_seeds_are_refused(tmp_path):
    done = app("+experiment=finetune", "task=nav2d", "seeds=2", "finetune.iterations=3", "finetune.fresh_placements=true",
               "finetune.confirm_seed=4", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and "into the held-out seeds 4..5" in done.stderr, done.stderr


def test_resuming_a_checkpoint_written_under_other_settings_is_refused_naming_the_keys(tmp_path):
    out = tmp_path / "run"
    first = app(*TINY, "finetune.iterations=1", "finetune.compare=[]", f"hydra.run.dir={out}")
    assert first.returncode == 0, first.stderr
    changed = app(*TINY, "finetune.iterations=2", "finetune.compare=[]", "finetune.learning_rate=1e-4",
                  f"hydra.run.dir={out}")
    assert changed.returncode != 0
    assert "other settings: finetune.learning_rate: 0.003 -> 0.0001" in changed.stderr, changed.stderr
    extended = app(*TINY, "finetune.iterations=2", "finetune.compare=[]", f"hydra.run.dir={out}")
    assert extended.returncode == 0, extended.stderr  # training further is what resuming is for
    assert [row["iteration"] for row in json.loads((out / "results.json").read_text())["finetune"]["curve"]] == [0, 1, 2]
