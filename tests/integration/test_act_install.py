"""The act extra's install on a fresh interpreter: why the torchvision fix exists, and that it works."""
import subprocess
import sys

import pytest

pytest.importorskip("lerobot")

from torch_proxpi.priors.act.torchvision_compat import torchvision_extension_loads  # noqa: E402

pytestmark = pytest.mark.integration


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
