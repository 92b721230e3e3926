"""MuJoCo Menagerie robots through the `mujoco-menagerie` package, with one clear error when absent.

On a user's machine the package downloads a model on first use; where the network is closed,
``MENAGERIE_ROOT`` points at a local Menagerie checkout (here: ``../shared/menagerie``).
"""
from __future__ import annotations

import os
from pathlib import Path

import mujoco


def _robot(name: str):
    try:
        import mujoco_menagerie
    except ImportError as error:  # the `sim` extra brings it
        raise ImportError(f"the {name!r} model needs the mujoco-menagerie package: pip install 'torch-proxpi[sim]'") from error
    try:
        return mujoco_menagerie.get(name)
    except mujoco_menagerie.MenagerieError as error:
        raise FileNotFoundError(f"MuJoCo Menagerie has no robot {name!r}: {error}") from error


def menagerie_dir(name: str) -> Path:
    """The model directory of Menagerie robot ``name`` (e.g. "franka_fr3"), downloaded on first use."""
    import mujoco_menagerie

    robot = _robot(name)
    try:
        return robot.path(progress=None)
    except mujoco_menagerie.MenagerieError as error:
        root = os.environ.get("MENAGERIE_ROOT")
        where = f"MENAGERIE_ROOT={root}" if root else "the Menagerie download cache"
        raise FileNotFoundError(
            f"MuJoCo Menagerie model {name!r} not found in {where} ({error}); set MENAGERIE_ROOT to a folder "
            f"holding {name}/ (a mujoco_menagerie checkout), or unset it to let mujoco-menagerie download it") from error


def menagerie_spec(name: str, entry: str | None = None) -> mujoco.MjSpec:
    """An editable ``MjSpec`` of a Menagerie entry point ("fr3", "scene", "g1", ...); robot only when None.

    Mesh and texture paths resolve against the model's own folder, so the spec compiles anywhere.
    """
    robot = _robot(name)
    entry = entry or robot.default_model
    directory = menagerie_dir(name)
    try:
        xml = directory / robot.entry(entry).file
    except Exception as error:  # UnknownEntryPointError names the valid entries
        raise ValueError(f"Menagerie robot {name!r}: {error}") from error
    spec = mujoco.MjSpec.from_file(str(xml))
    spec.meshdir = str(xml.parent / (spec.meshdir or ""))
    spec.texturedir = str(xml.parent / (spec.texturedir or ""))
    return spec
