import os

import pytest
import torch

import torch_proxpi  # noqa: F401  first, so MuJoCo picks offscreen EGL wherever a test imports it

if os.environ.get("PYTEST_XDIST_WORKER"):
    # `make test` runs one worker per core: more torch threads than that stall each other.
    torch.set_num_threads(1)

DEVICES = ["cpu"] + (["cuda"] if torch.cuda.is_available() else []) + (
    ["mps"] if getattr(torch.backends, "mps", None) and torch.backends.mps.is_available() else [])


@pytest.fixture(params=DEVICES)
def device(request):
    return torch.device(request.param)
