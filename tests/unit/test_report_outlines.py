"""Robot silhouettes for the trajectory figure: the nav2d footprint and the reach2d link chain."""
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.outlines import arm_outline, footprint_outline
from torch_proxpi.tasks.reach2d.robot import joint_points


def test_footprint_at_zero_yaw_is_the_axis_aligned_rectangle_closed():
    outline = footprint_outline([[1.0, 2.0, 0.0]], (0.8, 0.6))
    assert outline.shape == (1, 5, 2)
    np.testing.assert_allclose(outline[0], [[1.4, 2.3], [0.6, 2.3], [0.6, 1.7], [1.4, 1.7], [1.4, 2.3]])


def test_footprint_turns_with_the_heading_about_its_centre():
    outline = footprint_outline([[0.0, 0.0, np.pi / 2], [3.0, -1.0, 0.3]], (0.8, 0.6))[:, :4]
    # At yaw = 90 degrees the length lies along y; every pose keeps the centre and the side lengths.
    np.testing.assert_allclose(outline[0, 0], [-0.3, 0.4], atol=1e-12)
    np.testing.assert_allclose(outline.mean(axis=1), [[0.0, 0.0], [3.0, -1.0]], atol=1e-12)
    sides = np.linalg.norm(np.diff(outline, axis=1), axis=-1)
    np.testing.assert_allclose(sides, [[0.8, 0.6, 0.8]] * 2)
    heading = outline[1, 0] - outline[1, 1]  # front-left minus rear-left corner
    np.testing.assert_allclose(heading / 0.8, [np.cos(0.3), np.sin(0.3)])


def test_arm_chain_matches_the_reach2d_kinematics():
    q = torch.tensor([[0.3, -1.1, 0.7], [2.0, 0.4, -2.5]], dtype=torch.float64)
    lengths = (0.35, 0.30, 0.25)
    np.testing.assert_allclose(arm_outline(q.numpy(), lengths), joint_points(q, lengths).numpy(), atol=1e-12)


def test_arm_chain_starts_at_its_base():
    outline = arm_outline([[0.0, np.pi / 2]], (1.0, 0.5), base=(2.0, 1.0))
    np.testing.assert_allclose(outline[0], [[2.0, 1.0], [3.0, 1.0], [3.0, 1.5]], atol=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: footprint_outline([[0.0, 0.0]], (0.8, 0.6)), r"pose: expected shape \[B, 3\]"),
    (lambda: footprint_outline([[0.0, 0.0, 0.0]], (0.8, -0.6)), "footprint: expected 2 positive lengths"),
    (lambda: arm_outline([[0.0, 0.0, 0.0]], (0.35, 0.30)), "link_lengths: expected 3 positive lengths"),
    (lambda: arm_outline([0.0, 0.0, 0.0], (0.35, 0.30, 0.25)), r"joint_angles: expected shape \[B, n\]"),
    (lambda: arm_outline([[0.0]], (0.35,), base=(0.0,)), r"base: expected \(x, y\)"),
])
def test_bad_input_names_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()
