"""Make PyPI's torchvision importable beside a CPU-only torch, for LeRobot's (vision-free) ACT.

Why: LeRobot 0.3.2 imports torchvision at module level (``policies/act/modeling_act.py`` for the ResNet
backbone, ``datasets/utils.py`` for image transforms). PyPI's torchvision 0.28.0, the release built for
torch 2.13.0, is a CUDA build: its ``_C`` extension links ``libtorch_cuda.so`` and does not load against
the CPU torch wheel. torchvision tolerates that for every op but two: ``_meta_registrations`` calls
``torch.library.register_fake("torchvision::nms")`` (and ``qnms``) unconditionally, so ``import torchvision``
dies with "operator torchvision::nms does not exist". No CPU torchvision for torch 2.13 is on PyPI.

What: when (and only when) the extension cannot load, declare the two op schemas it would have defined,
so the fake registrations find them. Everything torchvision does in Python (models, transforms) then works;
its C++ ops (nms, roi_align, image decoding) stay unavailable, which costs nothing here: the ACT prior
has no camera input and its LeRobotDataset holds no images or videos. Where torchvision's extension loads
(a CPU build, or the CUDA torch it was built for), nothing is declared and torchvision registers its own ops.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
from pathlib import Path

import torch

# The ops that torchvision 0.28's _meta_registrations registers fake kernels for without checking that
# its extension loaded; schemas as in torchvision/csrc/ops/nms.cpp and quantized/cpu/qnms_kernel.cpp.
UNGUARDED_OP_SCHEMAS = {
    "nms": "(Tensor dets, Tensor scores, float iou_threshold) -> Tensor",
    "qnms": "(Tensor dets, Tensor scores, float iou_threshold) -> Tensor",
}


def torchvision_extension_loads() -> bool:
    """Does torchvision's compiled ``_C`` extension load against this torch? (Loads it when it does.)"""
    spec = importlib.util.find_spec("torchvision")
    if spec is None or not spec.submodule_search_locations:
        raise ImportError("torchvision is not installed; LeRobot needs it: pip install 'torch-proxpi[act]'")
    folder = Path(next(iter(spec.submodule_search_locations)))
    candidates = [folder / f"_C{suffix}" for suffix in importlib.machinery.EXTENSION_SUFFIXES]
    library = next((path for path in candidates if path.is_file()), None)
    if library is None:
        return False
    try:
        torch.ops.load_library(str(library))  # what torchvision.extension does; loading twice is a no-op
    except OSError:
        return False
    return True


def _op_exists(name: str) -> bool:
    try:
        getattr(torch.ops.torchvision, name)
    except (AttributeError, RuntimeError):
        return False
    return True


def ensure_torchvision_importable() -> None:
    """Call before anything imports torchvision (here: before importing lerobot). Idempotent."""
    if "torchvision" in sys.modules or torchvision_extension_loads():
        return
    for name, schema in UNGUARDED_OP_SCHEMAS.items():
        if not _op_exists(name):
            torch.library.define(f"torchvision::{name}", schema)
