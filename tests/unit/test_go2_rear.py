"""Go2 rear-up: the posture measures and eq. (26) on constructed traces (no MuJoCo)."""
import math

import pytest
import torch

from torch_proxpi.tasks.locomotion.go2_rear import RearCost
from torch_proxpi.tasks.locomotion.posture import body_axis, commanded_nose, heading
from torch_proxpi.tasks.locomotion.progress import pitch_progress, rear_progress, stand_progress_go2

Z_LOW, Z_HIGH, PITCH = 0.31, 0.65, math.radians(90.0)
LEVEL = torch.tensor([[1.0, 0.0]])


def pitched(degrees: float) -> torch.Tensor:
    """Nose-up pitch about the body y-axis (a negative rotation about y lifts the x-axis)."""
    half = math.radians(degrees) / 2
    return torch.tensor([math.cos(half), 0.0, -math.sin(half), 0.0])


def trace(heights, pitches):
    height = torch.tensor([heights], dtype=torch.float32)
    quat = torch.stack([pitched(p) for p in pitches])[None]
    return height, quat


def rear(heights, pitches):
    height, quat = trace(heights, pitches)
    return rear_progress(height, quat, LEVEL, torch.tensor([PITCH]), Z_LOW, Z_HIGH, PITCH).item()


def test_nose_is_the_body_x_axis_and_pitches_up():
    assert torch.allclose(body_axis(pitched(30.0), 0), torch.tensor([math.cos(math.pi / 6), 0.0, 0.5]), atol=1e-6)
    assert torch.allclose(body_axis(pitched(30.0), 2), torch.tensor([-0.5, 0.0, math.cos(math.pi / 6)]), atol=1e-6)
    assert torch.allclose(heading(pitched(30.0)), torch.tensor([1.0, 0.0]))
    assert torch.allclose(commanded_nose(LEVEL, torch.tensor([PITCH])), torch.tensor([[0.0, 0.0, 1.0]]), atol=1e-7)


@pytest.mark.parametrize("degrees, phi", [(0.0, 0.0), (45.0, 0.5), (90.0, 1.0), (120.0, 2 / 3)])
def test_pitch_progress_is_zero_level_one_at_the_command_and_falls_past_it(degrees, phi):
    _, quat = trace([0.3], [degrees])
    assert pitch_progress(quat, LEVEL, torch.tensor([PITCH]), PITCH).item() == pytest.approx(phi, abs=1e-5)


@pytest.mark.parametrize("height, degrees, expected", [
    (0.65, 90.0, 1.0),     # the command
    (0.48, 90.0, 0.5),     # vertical, half way up: the height term binds
    (0.65, 45.0, 0.5),     # high, half pitched: the pitch term binds
    (0.31, 0.0, 0.0),      # standing
    (0.20, 0.0, 0.0),      # below z_low: clipped at 0
])
def test_eq_26_is_the_minimum_of_height_and_pitch_progress(height, degrees, expected):
    assert rear([height] * 8, [degrees] * 8) == pytest.approx(expected, abs=1e-5)


def test_only_the_final_quarter_counts_and_components_are_averaged_before_clipping():
    # 12 steps: the final 3 alone score; their heights 0.31 + 0.34 * (1.3, 0.5, 0.9) average 0.9 of the
    # range (clipping each step first would give 0.8).
    heights = [0.2] * 9 + [Z_LOW + (Z_HIGH - Z_LOW) * f for f in (1.3, 0.5, 0.9)]
    assert rear(heights, [0.0] * 9 + [90.0] * 3) == pytest.approx(0.9, abs=1e-5)


def test_in_distribution_the_stand_is_scored_by_how_far_it_strays():
    def stand(heights, pitches):
        height, quat = trace(heights, pitches)
        return stand_progress_go2(height, quat, LEVEL, torch.tensor([Z_LOW]), Z_LOW, Z_HIGH, PITCH).item()

    assert stand([0.31] * 4, [0.0] * 4) == pytest.approx(1.0)
    assert stand([0.31] * 4, [45.0] * 4) == pytest.approx(0.5, abs=1e-5)
    assert stand([0.14] * 4, [0.0] * 4) == pytest.approx(0.5, abs=1e-5)  # fell 0.17 m: half the rear-up range
    assert stand([0.65] * 4, [90.0] * 4) == pytest.approx(0.0, abs=1e-6)  # reared instead of standing


def test_bad_trace_shapes_are_named():
    height, quat = trace([0.3, 0.3], [0.0, 0.0])
    with pytest.raises(ValueError, match="quat: expected shape"):
        rear_progress(height, quat[..., :3], LEVEL, torch.tensor([PITCH]), Z_LOW, Z_HIGH, PITCH)
    with pytest.raises(ValueError, match=r"height: expected shape \[B, N, ...\] with N >= 1 steps"):
        rear_progress(height[:, :0], quat[:, :0], LEVEL, torch.tensor([PITCH]), Z_LOW, Z_HIGH, PITCH)


def test_the_capture_point_weight_ramps_up_only_while_rearing():
    cost = RearCost(balance=150.0, balance_reared=1000.0, reared_from_deg=45.0)
    pitch = torch.deg2rad(torch.tensor([[0.0, 45.0, 60.0, 75.0, 100.0]] * 2))
    aimed, rearing = torch.deg2rad(torch.tensor([[75.0], [0.0]])), torch.tensor([[True], [False]])
    weight = cost.balance_at(pitch, aimed, rearing)
    assert torch.allclose(weight[0], torch.tensor([150.0, 150.0, 575.0, 1000.0, 1000.0]))
    assert torch.allclose(weight[1], torch.full((5,), 150.0))  # standing: four feet, the standing weight
    assert RearCost(balance=150.0, balance_reared=None).balance_at(pitch, aimed, rearing) == 150.0


@pytest.mark.parametrize("bad, message", [({"crouch_clearance": -0.1}, "cost.crouch_clearance: expected a height"),
                                          ({"balance_reared": -1.0}, "cost.balance_reared: expected a weight"),
                                          ({"reared_from_deg": 80.0},
                                           r"cost.reared_from_deg: expected a nose-up pitch in \[0, rear_pitch_deg\)"),
                                          ({"rear_pitch_deg": 0.0}, "cost.rear_pitch_deg: expected a nose-up pitch"),
                                          ({"rear_height": -1.0}, "cost.rear_height: expected a positive height")])
def test_bad_cost_settings_are_named(bad, message):
    with pytest.raises(ValueError, match=message):
        RearCost(**bad)
