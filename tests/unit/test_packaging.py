"""The wheel carries every module: each source folder is a package that setup.py discovers."""
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ROOTS = ("torch_proxpi", "tasks", "priors", "hardware", "conf")


@pytest.mark.parametrize("root", ROOTS)
def test_every_folder_with_modules_is_a_package(root):
    folders = {path.parent for path in (REPO / root).rglob("*.py") if "__pycache__" not in path.parts}
    missing = sorted(str(f.relative_to(REPO)) for f in folders if not (f / "__init__.py").is_file())
    assert not missing, f"folders with modules but no __init__.py leave the wheel: {missing}"


def test_missing_menagerie_model_names_the_fix(monkeypatch, tmp_path):
    pytest.importorskip("mujoco_menagerie")
    from torch_proxpi.menagerie import menagerie_spec

    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="MENAGERIE_ROOT"):
        menagerie_spec("franka_fr3")
