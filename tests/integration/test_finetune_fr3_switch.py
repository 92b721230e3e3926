"""+experiment=finetune task=fr3_switch end to end: the committed ACT prior tuned on a batch of simulated FR3s
commanded the switched target, scored alone on held-out start postures, then ProxPI with the tuned prior at K=8
against ProxPI with the original prior at K=32 through task=fr3_switch itself (FR3Env, the switch mid-episode)."""
import csv
import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def test_a_tiny_fr3_switch_run_writes_the_new_target_keys_the_curve_and_the_k8_comparison(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "+experiment=finetune", "task=fr3_switch", "seeds=2",
                           "finetune.iterations=1", "finetune.confirm_seeds=2", "finetune.new_target.episode_steps=4",
                           "finetune.new_target.compare_seeds=1", "finetune.compare=[]",
                           "finetune.loss=distill_nominal", "finetune.replay_steps=2", "finetune.replay_batch=4",
                           "task.episode_steps=8", "task.switch_time=0.06",
                           "threads=1", f"hydra.run.dir={out}"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    ft = json.loads((out / "results.json").read_text())["finetune"]
    assert ft["tuning_task"] == "fr3_new_target" and ft["new_target_steps"] == 4
    assert ft["confirm_seeds"] == [1000, 1001] and ft["tune_seeds"] == [0, 1]
    for when in ("before", "after"):
        assert 0.0 <= ft[f"prior_alone_new_target_{when}"] <= 1.0
        assert ft[f"prior_alone_new_target_{when}"] == ft[f"prior_alone_ood_{when}"]
    comparison = ft["switch_comparison"]
    assert comparison["seeds"] == [1000, 1000]
    for label in ("tuned_K8", "original_K32"):
        assert len(comparison[label]["progress"]) == 1 and 0.0 <= comparison[label]["progress_mean"] <= 1.0
    with (out / "learning_curve.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [int(row["iteration"]) for row in rows] == [0, 1] and float(rows[1]["loss"]) > 0
