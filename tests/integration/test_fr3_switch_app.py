"""task=fr3_switch on the MuJoCo twin: the plant is the hardware FR3Env, its command switches mid-episode,
and a short app run writes progress, the timing summary and the end-effector path that Fig. 4 is drawn from."""
import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from torch_proxpi.hardware.env import FR3Env
from torch_proxpi.tasks.fr3 import target_reach
from torch_proxpi.tasks.fr3.switch import FR3SwitchTask

pytestmark = pytest.mark.integration

SHORT = ["task=fr3_switch", "task.episode_steps=30", "task.switch_time=0.3", "controller.K=8",
         "show_progress=false", "threads=1"]


def app(*overrides):
    return subprocess.run([sys.executable, "-m", "torch_proxpi", *overrides], capture_output=True, text=True,
                          timeout=600)


def test_the_env_is_the_hardware_fr3_whose_command_switches():
    task = FR3SwitchTask(episode_steps=30, switch_time=0.3)
    env = task.make_env([0])
    assert isinstance(env, FR3Env)
    state = env.reset()
    start = target_reach.sample_start(target_reach.load_model(), 0)  # where the prior's evaluations start
    assert np.allclose(state[0, 1:8].double().numpy(), start, atol=1e-6)
    hold = state[:, 1:8].clone()
    commanded = [env.scene.goal_position[0].tolist()]
    for _ in range(30):
        env.step(hold)
        commanded.append(env.scene.goal_position[0].tolist())
    env.close()
    switched = [i for i, goal in enumerate(commanded) if np.allclose(goal, target_reach.SWITCH_TARGET_POS)]
    assert switched == list(range(15, 31))  # t = 0.3 s at 50 Hz
    assert np.allclose(commanded[0], target_reach.TARGET_POS)
    # holding still makes no progress toward the switched target
    assert task.progress(env.trace(), env.scene).item() == pytest.approx(0.0, abs=1e-3)


def test_a_short_run_records_progress_timing_and_the_path(tmp_path):
    out = tmp_path / "run"
    done = app(*SHORT, "scheme=proxpi", f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "results.json").read_text())
    assert record["task"] == "fr3_switch" and record["prior"] == "act" and record["seeds"] == 1
    assert 0.0 <= record["progress"][0] <= 1.0 and record["collisions"] == 0
    timing = record["plant_info"]
    assert timing["realtime"] is False and timing["planning_hz"] > 0 and timing["missed_deadlines"] == 0
    assert timing["rejected_targets"] == 0 and timing["stop_reason"] is None
    assert record["config"]["task"]["robot"] == "twin"
    with np.load(out / "diagnostics.npz") as diagnostics:
        assert diagnostics["ee_pos"].shape == (1, 31, 3) and diagnostics["plan_s"].shape == (1, 31)
        assert np.allclose(diagnostics["goal_position"][0], target_reach.SWITCH_TARGET_POS)  # the final scene
    report = subprocess.run([sys.executable, "-m", "torch_proxpi.report", str(out)], capture_output=True, text=True,
                            timeout=300)
    assert report.returncode == 0, report.stderr
    assert (out / "switch_fr3_switch_seed0.png").exists() and "| ProxPI | 0 |" in (out / "report.md").read_text()


@pytest.mark.parametrize("overrides, message", [
    (["task.robot=unknown"], "fr3_switch.robot: expected one of ['twin', 'franky'], got 'unknown'"),
    (["task.robot=franky"], "needs the robot's FCI address: task.robot_host="),
    (["task.backend=franky"], "fr3_switch.backend is now fr3_switch.robot"),
    (["seeds=2"], "fr3_switch drives one robot: expected seeds=1, got 2 seeds"),
])
def test_bad_input_is_one_clear_line(tmp_path, overrides, message):
    done = app(*SHORT, "scheme=proxpi", *overrides, f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and not (tmp_path / "run" / "results.json").exists()
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
