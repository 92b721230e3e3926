import pytest
import torch

from torch_proxpi.shift import shift_nominal


def test_shift_drops_first_step_and_repeats_last():
    U = torch.arange(2 * 4 * 3, dtype=torch.float32).view(2, 4, 3)
    shifted = shift_nominal(U)
    assert torch.equal(shifted[:, :3], U[:, 1:])
    assert torch.equal(shifted[:, 3], U[:, 3])


def test_shift_never_wraps_around_or_aliases():
    U = torch.arange(5, dtype=torch.float32).view(1, 5, 1)
    shifted = shift_nominal(U, fill="zero")
    assert shifted.flatten().tolist() == [1, 2, 3, 4, 0]
    shifted[0, 0, 0] = 99.0
    assert U[0, 1, 0] == 1.0


def test_shift_with_given_fill():
    U = torch.zeros(3, 2, 2)
    shifted = shift_nominal(U, fill=torch.tensor([1.0, -1.0]))
    assert torch.equal(shifted[:, -1], torch.tensor([[1.0, -1.0]] * 3))


@pytest.mark.parametrize("bad", [torch.zeros(4, 3), "last"])
def test_shift_rejects_bad_input(bad):
    with pytest.raises(ValueError):
        shift_nominal(bad if isinstance(bad, torch.Tensor) else torch.zeros(1, 2, 2), fill="wrap" if bad == "last" else "last")
