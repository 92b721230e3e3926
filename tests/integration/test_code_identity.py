"""The code a result was computed with is part of what identifies it: resume and pool on real nav2d runs of
copies of the package, laid out as an installed wheel is (tasks/, priors/, hardware/, conf/ inside it)."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
INSIDE = {"tasks": "tasks", "priors": "priors", "hardware": "hardware", "conf": "conf"}
RUN = ["task=nav2d", "task.ood=true", "task.episode_steps=10", "show_progress=false", "threads=1"]
COST = Path("torch_proxpi") / "tasks" / "nav2d" / "cost.py"


def package_copy(where: Path) -> Path:
    """The project's code at another path: what a second checkout, or another machine, runs."""
    package = where / "torch_proxpi"
    ignore = shutil.ignore_patterns("__pycache__")
    shutil.copytree(ROOT / "torch_proxpi", package, ignore=ignore)
    for folder, name in INSIDE.items():
        shutil.copytree(ROOT / folder, package / name, ignore=ignore)
    return where


def app(code: Path, out: Path, *overrides: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(code)}  # ahead of the editable install of this checkout
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", *RUN, *overrides, f"hydra.run.dir={out}"],
                          capture_output=True, text=True, timeout=600, cwd=code, env=env)
    assert done.returncode == 0, done.stderr
    return done


def read(folder: Path) -> dict:
    return json.loads((folder / "results.json").read_text())


@pytest.fixture(scope="module")
def copies(tmp_path_factory):
    root = tmp_path_factory.mktemp("code")
    return package_copy(root / "one"), package_copy(root / "two")


def test_the_record_names_the_imported_sources_of_the_copy_that_ran(copies, tmp_path):
    one, _ = copies
    app(one, tmp_path / "run", "seeds=1")
    record = read(tmp_path / "run")
    modules = record["code"]["modules"]
    assert "torch_proxpi.tasks.nav2d.cost" in modules and "torch_proxpi.mppi" in modules
    assert all(name.startswith("torch_proxpi") for name in modules)
    assert all(str(one) in path for path in record["files_sha256"])  # the copy's checkpoint, not this checkout's


def test_resume_reruns_after_a_cost_edit_and_a_finished_run_still_renders(tmp_path):
    code = package_copy(tmp_path / "code")
    out = tmp_path / "run"
    app(code, out, "seeds=1")
    first = read(out)
    assert "skipped" in app(code, out, "seeds=1").stdout  # nothing changed: resumed
    cost = code / COST
    cost.write_text(cost.read_text().replace("def ", "# edited: the next run must not reuse the result\ndef ", 1))
    again = app(code, out, "seeds=1")
    assert "skipped" not in again.stdout
    second = read(out)
    assert second["code"]["sha256"] != first["code"]["sha256"]
    assert second["code"]["modules"]["torch_proxpi.tasks.nav2d.cost"] != first["code"]["modules"][
        "torch_proxpi.tasks.nav2d.cost"]
    assert second["progress"] == first["progress"]  # a comment changes no result, only the identity
    rendered = app(code, out, "seeds=1", "render=true")
    assert "skipped" in rendered.stdout
    if "render: no video" in rendered.stdout:
        pytest.skip(f"this machine cannot render: {rendered.stdout.splitlines()[-2]}")
    assert (out / "seed0.mp4").stat().st_size > 0


def test_pool_joins_blocks_of_two_checkouts_of_the_same_code_and_refuses_other_code(copies, tmp_path):
    one, two = copies
    app(one, tmp_path / "a", "seeds=1")
    app(two, tmp_path / "b", "seed=1", "seeds=1")
    a, b = read(tmp_path / "a"), read(tmp_path / "b")
    assert set(a["files_sha256"]) != set(b["files_sha256"])  # the same checkpoint at two paths
    assert a["code"]["sha256"] == b["code"]["sha256"]
    pool = [sys.executable, "-m", "torch_proxpi.pool"]
    done = subprocess.run([*pool, str(tmp_path / "pooled"), str(tmp_path / "a"), str(tmp_path / "b")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert read(tmp_path / "pooled")["progress"] == a["progress"] + b["progress"]

    other = package_copy(tmp_path / "other")
    cost = other / COST
    cost.write_text(cost.read_text() + "\n# edited\n")
    app(other, tmp_path / "c", "seed=1", "seeds=1")
    refused = subprocess.run([*pool, str(tmp_path / "refused"), str(tmp_path / "a"), str(tmp_path / "c")],
                             capture_output=True, text=True, timeout=120)
    assert refused.returncode != 0 and "ran other code" in refused.stderr, refused.stderr
