"""The torchvision workaround of the act extra, in this process: idempotent, and nothing is faked.

Its effect on a fresh interpreter (plain import fails, fixed import works): tests/integration/test_act_install.py.
"""
import pytest

pytest.importorskip("lerobot")
torch = pytest.importorskip("torch")

from torch_proxpi.priors.act.torchvision_compat import (  # noqa: E402
    UNGUARDED_OP_SCHEMAS,
    ensure_torchvision_importable,
    torchvision_extension_loads,
)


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
