"""rsl-rl's OnPolicyRunner trains on the velocity environment, resumes, and its checkpoint becomes a prior."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

pytest.importorskip("rsl_rl")
from torch_proxpi.priors.unitree.rsl_rl_policy import rsl_rl_prior  # noqa: E402
from torch_proxpi.priors.unitree.train_rsl_rl import ACTOR, latest_checkpoint, train  # noqa: E402
from torch_proxpi.tasks.unitree import GO2, robot_model  # noqa: E402

pytestmark = pytest.mark.integration
SMALL_ACTOR = {**ACTOR, "hidden_dims": [32, 32]}


def test_training_resumes_and_its_checkpoint_is_a_prior(tmp_path):
    torch.set_num_threads(1)
    settings = dict(num_envs=4, num_steps_per_env=4, device="cpu", actor=SMALL_ACTOR)
    first = train(GO2, tmp_path, iterations=2, **settings)
    assert first.name == "model_1.pt" and (tmp_path / "deploy.yaml").is_file()
    resumed = train(GO2, tmp_path, iterations=1, resume=True, **settings)
    assert resumed == latest_checkpoint(tmp_path) and resumed.name == "model_2.pt"
    assert torch.load(resumed, weights_only=True)["iter"] == 2

    actor_cfg = json.loads((tmp_path / "actor.json").read_text())
    prior = rsl_rl_prior(GO2, horizon=5, checkpoint=resumed, deploy=tmp_path / "deploy.yaml", actor_cfg=actor_cfg)
    prior.reset(1, [0])
    U = prior(torch.tensor(robot_model(GO2).standing_state(), dtype=torch.float32)[None])
    assert U.shape == (1, 5, 12) and torch.isfinite(U).all()

    out = tmp_path / "run"  # the same checkpoint as the app's prior (its sizes read off its weights)
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "task=go2_rear", "scheme=proxpi", "prior=rsl_rl",
                           f"prior.checkpoint={resumed}", f"prior.deploy={tmp_path / 'deploy.yaml'}", "seeds=1",
                           "task.episode_steps=3", "controller.K=8", "show_progress=false", f"hydra.run.dir={out}"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    record = json.loads((out / "results.json").read_text())
    assert np.isfinite(record["progress"]).all() and str(resumed) in record["files_sha256"]


def test_resume_without_a_checkpoint_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="no model_<i>.pt"):
        train(GO2, tmp_path, iterations=1, num_envs=2, num_steps_per_env=2, resume=True, actor=SMALL_ACTOR)
