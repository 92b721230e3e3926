"""task=fr3_obstacle through the app, and the flow prior alone on the FR3 plant."""
import json
import os
import subprocess
import sys

import pytest
import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.app.runner import TaskCost
from torch_proxpi.prior_plan import PriorQuery
from torch_proxpi.priors.flow_matching.evaluate import prior_alone
from torch_proxpi.priors.flow_matching.prior import load_flow_prior
from torch_proxpi.priors.flow_matching.task_config import fr3_task

pytestmark = pytest.mark.integration

SHORT = ["task=fr3_obstacle", "seeds=1", "task.episode_steps=10", "show_progress=false", "threads=1"]


def app(*overrides, env=None):
    return subprocess.run([sys.executable, "-m", "torch_proxpi", *overrides], capture_output=True, text=True,
                          timeout=600, env=env)


def test_proxpi_run_uses_the_flow_prior_and_records_its_files(tmp_path):
    out = tmp_path / "run"
    done = app(*SHORT, "task.ood=true", "scheme=proxpi", f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "results.json").read_text())
    assert record["prior"] == "flow" and record["K"] == 32 and record["T"] == 20 and record["lam"] == 30.0
    assert record["config"]["controller"]["noise"] == "single_instance"
    files = record["files_sha256"]
    assert any(f.endswith("fr3_flow.pt") for f in files) and any(f.endswith("fr3.xml") for f in files)


def test_residual_mppi_is_refused_for_want_of_a_likelihood(tmp_path):
    done = app(*SHORT, "task.ood=true", "scheme=residual_mppi", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0
    assert "likelihood" in done.stderr and "flow" in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_a_command_outside_the_workspace_is_one_clear_line(tmp_path):
    done = app(*SHORT, "scheme=vanilla", "task.scenario.goal_position=[1.5,0.0,0.3]",
               "task.scenario.goal_quat=[0.0,1.0,0.0,0.0]", f"hydra.run.dir={tmp_path / 'run'}")
    assert done.returncode != 0 and not (tmp_path / "run" / "results.json").exists()
    assert "goal_position (1.5, 0.0, 0.3) is outside the FR3's reachable workspace" in done.stderr


def test_a_missing_menagerie_model_names_the_fix(tmp_path):
    env = {**os.environ, "MENAGERIE_ROOT": str(tmp_path)}
    done = app(*SHORT, "scheme=vanilla", f"hydra.run.dir={tmp_path / 'run'}", env=env)
    assert done.returncode != 0 and "MENAGERIE_ROOT" in done.stderr


@pytest.fixture(scope="module")
def task_and_prior():
    task, _ = fr3_task()
    return task, load_flow_prior(task, task.controller_defaults["T"])


def test_prior_alone_reaches_in_free_space(task_and_prior):
    task, prior = task_and_prior
    result = prior_alone(task, prior, [0, 1, 2], ood=False)
    # measured 0.96, 0.97, 0.83 (seeds 0-49: mean 0.914, median 0.96, two seeds stall)
    progress = result["progress"]
    assert not any(result["collided"]) and sum(progress) / 3 > 0.9 and min(progress) > 0.75


def test_prior_alone_collides_with_the_sphere_across_its_reach(task_and_prior):
    task, prior = task_and_prior
    result = prior_alone(task, prior, [0, 1, 2], ood=True)
    assert all(result["collided"]) and max(result["progress"]) == 0.0


def test_the_flow_prior_queried_beside_the_mujoco_rollout_gives_the_sequential_replans(task_and_prior):
    task, prior = task_and_prior
    d = task.controller_defaults
    low, high = task.action_bounds()
    actions = {}
    for beside in (False, True):
        env = task.make_env([0, 1], ood=True)
        model = task.make_planning_model(env, "mujoco", threads=2)
        cost = TaskCost(task, model, env.scene)
        ctrl = MPPI(horizon=d["T"], action_dim=7, num_samples=d["K"], sigma=d["sigma"], temperature=d["lam"],
                    scheme=schemes.ProxPI(alpha=d["alpha"]), noise=d["noise"], action_low=low, action_high=high,
                    rollout_cost=cost)
        state = env.reset()
        ctrl.reset(2, seeds=[0, 1], nominal=task.initial_nominal(state, d["T"]))
        prior.reset(2, [0, 1])
        taken = []
        with torch.no_grad():
            for _ in range(5):
                plan = PriorQuery(prior, state, env.scene) if beside else prior(state, env.scene)
                action, _ = ctrl(state, prior=plan)
                taken.append(action)
                state = env.step(action)
        actions[beside] = torch.stack(taken)
        model.close()
        env.close()
    assert torch.equal(actions[False], actions[True])
