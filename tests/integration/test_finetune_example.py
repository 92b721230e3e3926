"""examples/learning_loop.py: torch_proxpi in a user's own training loop, run briefly."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]


def test_the_learning_loop_example_runs_briefly():
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "learning_loop.py"), "--episodes", "1",
                           "--robots", "2", "--steps", "3"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("episode 0: ProxPI progress") and lines[-1].startswith("held-out seeds")


def test_the_code_in_the_learning_loop_doc_runs_briefly():
    text = (ROOT / "docs" / "learning_loop.md").read_text()
    code = "\n".join(re.findall(r"```python\n(.*?)```", text, flags=re.S))
    assert "B, steps = 16, task.episode_steps" in code
    namespace: dict = {}
    exec(compile(code.replace("B, steps = 16, task.episode_steps", "B, steps = 2, 3"), "learning_loop.md", "exec"),
         namespace)
    assert namespace["progress"].shape == (2,) and namespace["step"].loss > 0
