"""Eq. 25: min of position and orientation error reduction, averaged over the final 25%, then clipped; 0 on collision."""
import math

import pytest
import torch

from torch_proxpi.tasks.fr3.progress import fr3_progress, rotation_error


def _about_z(angles):
    a = torch.as_tensor(angles, dtype=torch.float64)
    return torch.stack((torch.cos(a / 2), torch.zeros_like(a), torch.zeros_like(a), torch.sin(a / 2)), -1)


def _episode(distances, angles):
    """B=1 episode whose end effector lies `distances` along x from the goal, rotated `angles` about z."""
    pos = torch.zeros(1, len(distances), 3, dtype=torch.float64)
    pos[0, :, 0] = torch.as_tensor(distances, dtype=torch.float64)
    return pos, _about_z(angles)[None]


GOAL_POS = torch.zeros(1, 3, dtype=torch.float64)
GOAL_QUAT = _about_z([0.0])
FREE = torch.tensor([False])


def test_rotation_error_is_the_angle_and_ignores_the_quaternion_sign():
    q = _about_z([0.5])
    assert rotation_error(q, GOAL_QUAT).item() == pytest.approx(0.5)
    assert rotation_error(-q, GOAL_QUAT).item() == pytest.approx(0.5)


def test_reached_pose_scores_one_and_collision_zero():
    pos, quat = _episode([0.4, 0.2, 0.0, 0.0, 0.0], [1.0, 0.5, 0.0, 0.0, 0.0])
    assert fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE).item() == pytest.approx(1.0)
    assert fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, torch.tensor([True])).item() == 0.0


def test_the_worse_component_decides():
    # 8 steps, final window = last 2: position error 0.1 of 0.4 (0.75), orientation 0.5 of 1.0 (0.5)
    pos, quat = _episode([0.4] + [0.2] * 6 + [0.1] * 2, [1.0] + [0.5] * 8)
    assert fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE).item() == pytest.approx(0.5)


def test_components_are_averaged_before_clipping():
    # final window errors 0 and 0.8 from e0 = 0.4: (1 + (-1)) / 2 = 0 averaged first; clipped first 0.5
    pos, quat = _episode([0.4] * 7 + [0.0, 0.8], [1.0] + [0.0] * 8)
    assert fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE).item() == pytest.approx(0.0)


def test_final_window_is_the_last_quarter_of_the_steps():
    # 4 steps after reset: ceil(4 / 4) = 1 step in the window
    pos, quat = _episode([0.4, 0.0, 0.0, 0.0, 0.2], [1.0, 0.0, 0.0, 0.0, 0.0])
    assert fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE).item() == pytest.approx(0.5)
    assert math.ceil(0.25 * 4) == 1


def test_too_short_an_episode_is_named():
    pos, quat = _episode([0.4], [1.0])
    with pytest.raises(ValueError, match="ee_pos"):
        fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE)


def test_zero_initial_error_is_named():
    pos, quat = _episode([0.4, 0.2, 0.1], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="initial e_theta"):
        fr3_progress(pos, quat, GOAL_POS, GOAL_QUAT, FREE)
