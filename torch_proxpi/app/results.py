"""The results file of one run (docs/design.md, Contracts): written atomically, read back strictly."""
from __future__ import annotations

import json
import math
import os
import secrets
from pathlib import Path
from typing import Any, Optional

import numpy as np

RESULTS_NAME = "results.json"
DIAGNOSTICS_NAME = "diagnostics.npz"
REQUIRED_KEYS = ("task", "ood", "scheme", "prior", "seeds", "K", "T", "sigma_scale", "lam", "alpha", "rho",
                 "progress", "progress_mean", "progress_std", "collisions", "ess_over_k_median",
                 "reset_fraction", "wall_s", "control_steps_per_s", "device", "version")


def _atomic_write(path: Path, write) -> None:
    """Write through a temp file in the same folder, then rename: a reader never sees half a file.

    The temp file is created with mode 0666 less the umask, as open() would create ``path`` itself
    (mkstemp's 0600 would survive the rename and lock colleagues sharing a results folder out).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.parent / f".{path.name}.{secrets.token_hex(8)}.tmp"
    handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def write_results(directory: Path, record: dict) -> Path:
    missing = [key for key in REQUIRED_KEYS if key not in record]
    if missing:
        raise ValueError(f"results record is missing {missing}")
    text = json.dumps({k: _json_safe(v) for k, v in record.items()}, indent=1).encode()
    path = Path(directory) / RESULTS_NAME
    _atomic_write(path, lambda stream: stream.write(text))
    return path


def write_diagnostics(directory: Path, arrays: dict[str, np.ndarray]) -> Path:
    path = Path(directory) / DIAGNOSTICS_NAME
    _atomic_write(path, lambda stream: np.savez_compressed(stream, **arrays))
    return path


def read_results(path: Path) -> Optional[dict]:
    """The record in ``path``, or None when it is missing, unreadable or incomplete."""
    try:
        record = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or any(key not in record for key in REQUIRED_KEYS):
        return None
    if not isinstance(record["progress"], list) or len(record["progress"]) != record["seeds"]:
        return None
    return record
