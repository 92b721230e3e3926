"""The torchvision workaround of the act extra: torchvision and LeRobot's ACT import, and nothing is faked."""
import subprocess
import sys

import pytest

pytest.importorskip("lerobot")
torch = pytest.importorskip("torch")

from torch_proxpi.priors.act.torchvision_compat import (  # noqa: E402
    UNGUARDED_OP_SCHEMAS,
    ensure_torchvision_importable,
    torchvision_extension_loads,
)


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


def test_plain_import_fails_exactly_when_the_extension_does_not_load():
    """The reason for the workaround, checked on this install rather than assumed."""
    plain = _python("import torchvision")
    if torchvision_extension_loads():
        assert plain.returncode == 0, plain.stderr
    else:
        assert plain.returncode != 0
        assert "operator torchvision::nms does not exist" in plain.stderr


def test_after_the_fix_torchvision_lerobot_act_and_the_dataset_import():
    fixed = _python(
        "from torch_proxpi.priors.act.torchvision_compat import ensure_torchvision_importable\n"
        "ensure_torchvision_importable()\n"
        "import torch, torchvision\n"
        "from lerobot.policies.act.modeling_act import ACTPolicy\n"
        "from lerobot.datasets.lerobot_dataset import LeRobotDataset\n"
        "net = torchvision.models.resnet18(weights=None).eval()\n"  # torchvision's Python side works
        "print(tuple(net(torch.zeros(1, 3, 32, 32)).shape))\n"
    )
    assert fixed.returncode == 0, fixed.stderr
    assert fixed.stdout.strip().endswith("(1, 1000)")


def test_the_fix_is_idempotent_and_leaves_the_ops_declared():
    ensure_torchvision_importable()
    ensure_torchvision_importable()
    import torchvision  # noqa: F401

    for name in UNGUARDED_OP_SCHEMAS:
        assert getattr(torch.ops.torchvision, name) is not None


def test_a_declared_op_without_a_kernel_fails_loudly_when_called():
    """Only the schema is declared: calling nms raises torch's error, it never returns a made-up result."""
    ensure_torchvision_importable()
    import torchvision

    if torchvision_extension_loads():
        pytest.skip("torchvision's own ops are loaded here")
    boxes, scores = torch.tensor([[0.0, 0.0, 1.0, 1.0]]), torch.tensor([1.0])
    with pytest.raises((RuntimeError, NotImplementedError)):
        torchvision.ops.nms(boxes, scores, 0.5)
