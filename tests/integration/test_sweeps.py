"""Sweeps are plain Hydra multiruns: parallel locally, resumable, and able to go to a cluster engine."""
import json
import subprocess
import sys

import pytest
from omegaconf import OmegaConf

pytestmark = pytest.mark.integration

TINY = ["task=nav2d", "scheme=vanilla", "seeds=2", "task.episode_steps=5", "show_progress=false"]


def multirun(sweep_dir, *overrides):
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "-m", *TINY, *overrides, f"hydra.sweep.dir={sweep_dir}"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done


def results(sweep_dir):
    return sorted(sweep_dir.rglob("results.json"))


def test_a_sweep_started_again_reruns_only_missing_or_partial_runs(tmp_path):
    multirun(tmp_path, "controller.K=8,16,32", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    files = results(tmp_path)
    assert len(files) == 3
    files[0].unlink()  # killed before it finished
    files[1].write_text('{"task": "nav2d", "progress": [0.1')  # a partial file from an older writer
    untouched = files[2].read_text()
    again = multirun(tmp_path, "controller.K=8,16,32", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    assert again.stdout.count("skipped") == 1
    assert all(json.loads(f.read_text())["seeds"] == 2 for f in results(tmp_path))
    assert files[2].read_text() == untouched


def test_the_ray_launcher_runs_a_multirun_on_a_local_ray_instance(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_ray_launcher")
    multirun(tmp_path, "controller.K=8,16", "hydra/launcher=ray", "+hydra.launcher.ray.init.num_cpus=2")
    assert sorted(json.loads(f.read_text())["K"] for f in results(tmp_path)) == [8, 16]


def test_the_submitit_launcher_runs_a_multirun_as_local_jobs(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    # submitit's local controller races its parent to create a per-job `%j` folder and loses under load
    # (FileNotFoundError on the job log); one shared folder exists before any job starts.
    multirun(tmp_path, "controller.K=8,16", "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10",
             f"hydra.launcher.submitit_folder={tmp_path}/.submitit")
    assert len(results(tmp_path)) == 2


def test_optuna_tunes_on_one_seed_range_and_confirms_on_another(tmp_path):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "+experiment=tune", "seeds=2", "task.episode_steps=5",
                           "hydra.sweeper.n_trials=2", f"hydra.sweep.dir={tmp_path}"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    study = OmegaConf.load(tmp_path / "optimization_results.yaml")
    heldout = OmegaConf.load(tmp_path / "heldout_results.yaml")
    assert heldout.best_params == study.best_params
    assert list(heldout.tuning.seeds) == [0, 1] and list(heldout.heldout.seeds) == [1000, 1001]
    record = json.loads((tmp_path / "heldout" / "results.json").read_text())
    assert (record["seed"], record["seeds"]) == (1000, 2)
    assert record["alpha"] == pytest.approx(study.best_params["scheme.alpha"])
    assert record["lam"] == pytest.approx(study.best_params["controller.lam"])
    assert heldout.heldout.progress_mean == pytest.approx(record["progress_mean"])
