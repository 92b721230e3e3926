"""Where the Unitree RL Lab policies (``<folder>/policy.onnx`` + ``deploy.yaml``) are on this machine."""
from __future__ import annotations

import os
from pathlib import Path

ROOT_VARIABLE = "UNITREE_RL_LAB_ROOT"
# Beside a checkout: <checkout>/../shared/priors/unitree_rl_lab (this file is <checkout>/priors/unitree/...).
_BESIDE_CHECKOUT = Path(__file__).resolve().parents[2].parent / "shared" / "priors" / "unitree_rl_lab"


def policy_root() -> Path:
    """``$UNITREE_RL_LAB_ROOT``, else the shared folder beside the checkout."""
    root = os.environ.get(ROOT_VARIABLE)
    return Path(root) if root else _BESIDE_CHECKOUT


def policy_dir(folder: str, directory: str | Path | None = None) -> Path:
    """The policy folder: ``directory`` when given, else ``folder`` under :func:`policy_root`."""
    path = Path(directory) if directory is not None else policy_root() / folder
    missing = [name for name in ("policy.onnx", "deploy.yaml") if not (path / name).is_file()]
    if missing:
        raise FileNotFoundError(f"Unitree RL Lab policy folder {path} lacks {missing}; set {ROOT_VARIABLE} to the "
                                f"folder holding {folder}/ (policy.onnx + deploy.yaml) or pass its directory")
    return path
