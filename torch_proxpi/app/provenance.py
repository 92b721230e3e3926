"""Where a result came from: the canonical hash of its resolved config, the files it loaded, the code.

A resumed sweep reuses a result only when the config hash, the sha256 of every file the run loaded
(checkpoints, robot models) and the source of every project module it imported are unchanged, so no
result of another configuration or of other code is reused.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import subprocess
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Optional

# Config keys that cannot change a result: how it is shown, whether it may be skipped, its video.
NON_RESULT_KEYS = ("show_progress", "resume", "render")


def result_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """The resolved run config less the keys that cannot change the result."""
    return {k: v for k, v in config.items() if k not in NON_RESULT_KEYS}


def config_hash(config: Mapping[str, Any]) -> str:
    """sha256 of the canonical JSON of ``config`` (keys sorted, no whitespace)."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_hashes(paths: Iterable[Path]) -> dict[str, str]:
    """{absolute path: sha256} of every file, in a stable order."""
    return {str(p): file_sha256(p) for p in sorted({Path(p).resolve() for p in paths})}


def files_unchanged(recorded: Mapping[str, str]) -> bool:
    """Every recorded file still exists with the recorded sha256."""
    return all(Path(p).is_file() and file_sha256(Path(p)) == sha for p, sha in recorded.items())


def git_commit(directory: Path) -> Optional[dict[str, Any]]:
    """{"commit", "dirty"} of the checkout holding ``directory``, or None outside one (a wheel install)."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(directory), *args], capture_output=True, text=True,
                              check=True, timeout=10).stdout.strip()
    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit, "dirty": dirty}


# The project's own packages (tasks/, priors/, hardware/ import as torch_proxpi.*): the code a result depends on.
PROJECT_PACKAGE = "torch_proxpi"


def code_identity() -> dict[str, Any]:
    """{"sha256": one digest, "modules": {module: sha256 of its source}} over every project module imported so
    far (call it after the run): named by module, not path, so two checkouts of the same code agree."""
    modules = {}
    for name, module in sorted(sys.modules.items()):
        path = getattr(module, "__file__", None)
        if (name == PROJECT_PACKAGE or name.startswith(PROJECT_PACKAGE + ".")) and path and path.endswith(".py"):
            modules[name] = file_sha256(Path(path))
    return {"sha256": config_hash(modules), "modules": modules}


def code_unchanged(recorded: Mapping[str, Any] | None) -> bool:
    """Every module a recorded ``code_identity()`` names still has the recorded source (None: no record, so no)."""
    if not recorded or not isinstance(recorded.get("modules"), Mapping):
        return False
    for name, sha in recorded["modules"].items():
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            return False
        if spec is None or not spec.origin or not Path(spec.origin).is_file() or file_sha256(Path(spec.origin)) != sha:
            return False
    return True
