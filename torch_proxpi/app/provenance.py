"""Where a result came from: the canonical hash of its resolved config, the files it loaded, the code.

A resumed sweep reuses a result only when the config hash and the sha256 of every file the run
loaded (checkpoints, robot models) are unchanged, so no result of another configuration is reused.
"""
from __future__ import annotations

import hashlib
import json
import subprocess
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
