"""The ACT prior's training scenario: FR3 model, random starts, damped least-squares IK."""
import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("mujoco_menagerie")

from torch_proxpi.priors.act.ik import damped_pseudo_inverse, site_jacobian, solve_ik  # noqa: E402
from torch_proxpi.tasks.fr3 import target_reach  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return target_reach.load_model()


def test_the_full_physics_state_is_time_q_dq(model):
    assert mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS) == 1 + 7 + 7
    assert target_reach.substeps(model) == 10  # 2 ms physics steps, 50 Hz control


def test_target_orientation_is_the_home_flange_pointing_down(model):
    data = mujoco.MjData(model)
    data.qpos[:] = target_reach.home_qpos(model)
    mujoco.mj_forward(model, data)
    _, quat = target_reach.site_pose(data, target_reach.site_id(model))
    assert np.linalg.norm(target_reach.orientation_error(quat, target_reach.TARGET_QUAT)) < 1e-3
    flange_z = data.site_xmat[target_reach.site_id(model)].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(flange_z, [0.0, 0.0, -1.0], atol=1e-6)


def test_orientation_error_is_the_rotation_vector():
    angle = 0.3
    about_z = np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])
    np.testing.assert_allclose(target_reach.orientation_error(np.array([1.0, 0, 0, 0]), about_z), [0, 0, angle], atol=1e-12)
    np.testing.assert_allclose(target_reach.orientation_error(about_z, about_z), 0.0, atol=1e-12)


def test_random_starts_are_reproducible_valid_and_spread(model):
    data = mujoco.MjData(model)
    starts = np.stack([target_reach.sample_start(model, seed, data) for seed in range(10)])
    np.testing.assert_array_equal(starts[3], target_reach.sample_start(model, 3))
    assert np.all(starts >= model.jnt_range[:, 0]) and np.all(starts <= model.jnt_range[:, 1])
    assert starts.std(axis=0).min() > 0.1
    for q in starts:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        assert data.ncon == 0
        assert data.site_xpos[target_reach.site_id(model), 2] > target_reach.MIN_START_HEIGHT


def test_ik_reaches_the_training_pose_within_the_joint_limits(model):
    site = target_reach.site_id(model)
    q = solve_ik(model, target_reach.home_qpos(model), site, target_reach.TARGET_POS, target_reach.TARGET_QUAT)
    assert np.all(q >= model.jnt_range[:, 0]) and np.all(q <= model.jnt_range[:, 1])
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    position_error, rotation_error = target_reach.pose_error(data, site)
    assert position_error < 1e-6 and rotation_error < 1e-6


def test_ik_names_an_unreachable_target(model):
    far = np.array([2.0, 0.0, 0.3])
    with pytest.raises(RuntimeError, match="did not reach"):
        solve_ik(model, target_reach.home_qpos(model), target_reach.site_id(model), far, target_reach.TARGET_QUAT,
                 iterations=50)


def test_damped_pseudo_inverse_approaches_the_pseudo_inverse(model):
    data = mujoco.MjData(model)
    data.qpos[:] = target_reach.home_qpos(model)
    mujoco.mj_forward(model, data)
    jac = site_jacobian(model, data, target_reach.site_id(model))
    np.testing.assert_allclose(damped_pseudo_inverse(jac, 1e-6), np.linalg.pinv(jac), atol=1e-6)
