"""examples/learning_loop.py: torch_proxpi in a user's own training loop, run briefly."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]


def test_the_learning_loop_example_runs_briefly_and_resumes(tmp_path):
    command = [sys.executable, str(ROOT / "examples" / "learning_loop.py"), "--iterations", "1", "--robots", "2",
               "--steps", "3", "--out", str(tmp_path)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("iteration 0: held-out prior alone ID") and lines[1].startswith("iteration 1: loss")
    assert lines[-1].startswith("learning curve:") and (tmp_path / "learning_curve.csv").is_file()
    again = subprocess.run(command, capture_output=True, text=True, timeout=600)  # finished: resumed, nothing to do
    assert again.returncode == 0 and again.stdout.splitlines()[:2] == lines[:2]


def test_the_code_in_the_learning_loop_doc_runs_briefly():
    text = (ROOT / "docs" / "learning_loop.md").read_text()
    code = "\n".join(re.findall(r"```python\n(.*?)```", text, flags=re.S))
    assert "B, steps = 16, task.episode_steps" in code
    namespace: dict = {}
    exec(compile(code.replace("B, steps = 16, task.episode_steps", "B, steps = 2, 3"), "learning_loop.md", "exec"),
         namespace)
    assert namespace["progress"].shape == (2,) and namespace["step"].loss > 0
    assert [row["iteration"] for row in namespace["curve"]] == [0, 1] and namespace["curve"][1]["loss_rehearsal"] > 0
