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
    # What tuning changes is measured in the test below; here, every score is recorded where it belongs.
    for scores in (ft, ft["confirm"]):
        assert {f"prior_alone_{split}_{when}" for split in ("id", "ood") for when in ("before", "after")} <= set(scores)
    assert ft["prior_alone_id_before"] == ft["before"]["tune"]["prior_alone"]["id"]["progress_mean"]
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


def test_the_weighted_objective_loss_tunes_the_prior_through_the_app_and_its_loss_falls(tmp_path):
    """The twin-free loss (sum_k w_k J_k) through +experiment=finetune on nav2d: three OOD episodes on the same
    two seeds. Measured here: its mean loss per episode 39.0 -> 30.6 -> 29.9, and the prior alone, which hits
    the unseen obstacle before tuning (OOD progress 0.0), reaches 0.207 after (it forgets the ID world:
    0.98 -> 0.21, the cost of tuning online on OOD episodes only)."""
    out = tmp_path / "run"
    done = app("+experiment=finetune", "task=nav2d", "seeds=2", "task.episode_steps=30", "finetune.episodes=3",
               "finetune.losses=[weighted_objective]", "finetune.learning_rate=1e-2", f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    ft = json.loads((out / "results.json").read_text())["finetune"]
    assert ft["through_controller"] == ["weighted_objective"]
    history = ft["history"]["weighted_objective"]
    assert all(g is not None and g > 0 for g in history["grad_norm"])  # the gradient reached the prior every step
    per_episode = [sum(history["loss"][e * 30:(e + 1) * 30]) / 30 for e in range(3)]
    assert per_episode[2] < 0.9 * per_episode[0], per_episode
    assert ft["prior_alone_ood_after"] > ft["prior_alone_ood_before"] + 0.1


def test_overlapping_confirmation_seeds_are_refused(tmp_path):
    done = app("+experiment=finetune", "seeds=2", "finetune.confirm_seed=1", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and "overlap the tuning seeds" in done.stderr

