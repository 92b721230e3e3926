"""The kneel / tip rule the Go2's cost latches and its results count (no MuJoCo)."""
import math

import pytest
import torch

from torch_proxpi.tasks.locomotion.falls import FallLimits, first_step, knelt, latched, pitch_from, roll_from, tipped

LEVEL = torch.tensor([1.0, 0.0])


def pitched(degrees: float) -> torch.Tensor:
    """Nose-up pitch about the body y-axis (a negative rotation about y lifts the x-axis)."""
    half = math.radians(degrees) / 2
    return torch.tensor([math.cos(half), 0.0, -math.sin(half), 0.0])


def rolled(degrees: float) -> torch.Tensor:
    half = math.radians(degrees) / 2
    return torch.tensor([math.cos(half), math.sin(half), 0.0, 0.0])


@pytest.mark.parametrize("degrees", [0.0, 30.0, 75.0, 89.9, 90.0, 90.1, 120.0, -20.0])
def test_pitch_is_defined_through_the_vertical_and_past_it(degrees):
    assert pitch_from(pitched(degrees), LEVEL).item() == pytest.approx(math.radians(degrees), abs=1e-5)


def test_roll_is_the_y_axis_leaving_the_floor_plane_at_any_pitch():
    assert roll_from(rolled(25.0)).item() == pytest.approx(math.radians(25.0), abs=1e-5)
    assert roll_from(pitched(80.0)).abs().item() < 1e-6


@pytest.mark.parametrize("quat, expected", [(pitched(75.0), False), (pitched(115.0), True), (pitched(-40.0), True),
                                            (rolled(45.0), True), (rolled(20.0), False)])
def test_tipped_is_outside_the_pitch_or_roll_limits(quat, expected):
    assert tipped(quat, LEVEL, FallLimits()).item() is expected


def test_knelt_when_a_joint_or_trunk_end_nears_the_floor():
    limits = FallLimits(joint_clearance=0.07, trunk_clearance=0.04)
    joint, trunk = torch.tensor([0.2, 0.05, 0.2]), torch.tensor([0.3, 0.3, 0.03])
    assert knelt(joint, trunk, torch.zeros(3), limits).tolist() == [False, True, True]


def test_reared_the_knees_must_stay_higher():
    limits = FallLimits(joint_clearance=0.03, reared_joint_clearance=0.08, reared_pitch_deg=45.0)
    joint, trunk = torch.tensor([0.05, 0.05, 0.12]), torch.full((3,), 0.3)
    pitch = torch.deg2rad(torch.tensor([20.0, 84.0, 84.0]))  # crouched on four feet; sat on the shins; reared
    assert knelt(joint, trunk, pitch, limits).tolist() == [False, True, False]
    assert not knelt(joint, trunk, pitch, FallLimits(joint_clearance=0.03)).any()  # off by default


def test_a_fall_is_latched_to_the_end_of_the_horizon_and_its_first_step_found():
    event = torch.tensor([[False, True, False, False], [False, False, False, False]])
    assert latched(event).tolist() == [[False, True, True, True], [False, False, False, False]]
    assert first_step(event).tolist() == [1, -1]


@pytest.mark.parametrize("bad", [{"joint_clearance": -0.1}, {"reared_joint_clearance": -0.1}, {"reared_pitch_deg": 95.0},
                                 {"max_pitch_deg": 200.0}, {"min_pitch_deg": 5.0}, {"max_roll_deg": 95.0}])
def test_bad_limits_are_named(bad):
    with pytest.raises(ValueError, match="falls"):
        FallLimits(**bad)
