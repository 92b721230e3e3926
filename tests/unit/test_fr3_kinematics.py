"""pytorch-kinematics on the FR3 (built through the mujoco 4 work-arounds) agrees with MuJoCo."""
import mujoco
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.fr3.kinematics import end_effector_pose, fr3_chain, mjcf_with_assets, quaternion
from torch_proxpi.tasks.fr3.robot import END_EFFECTOR, JOINTS, LINKS, fr3_spec, joint_limits

POSITION_TOLERANCE = 1e-6  # [m] float64 chain against mj_kinematics
ROTATION_TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def chain():
    return fr3_chain(torch.float64)


@pytest.fixture(scope="module")
def robot():
    model = fr3_spec("fr3").compile()
    return model, mujoco.MjData(model)


def test_chain_has_the_arm_joints_in_order_and_limits_of_the_model(chain, robot):
    model, _ = robot
    assert tuple(chain.get_joint_parameter_names()) == JOINTS
    limits = joint_limits(model)
    assert np.allclose(chain.low.numpy(), limits[:, 0]) and np.allclose(chain.high.numpy(), limits[:, 1])


def test_forward_kinematics_matches_mujoco_on_random_configurations(chain, robot):
    model, data = robot
    limits = joint_limits(model)
    q = np.random.default_rng(0).uniform(limits[:, 0], limits[:, 1], size=(64, 7))
    frames = chain.forward_kinematics(torch.from_numpy(q), end_only=False)
    for i, qi in enumerate(q):
        data.qpos[:] = qi
        mujoco.mj_kinematics(model, data)
        for name in LINKS:
            m = frames[name].get_matrix()[i].numpy()
            assert np.linalg.norm(m[:3, 3] - data.body(name).xpos) < POSITION_TOLERANCE
            assert np.abs(m[:3, :3] - data.body(name).xmat.reshape(3, 3)).max() < ROTATION_TOLERANCE
        m = frames[END_EFFECTOR].get_matrix()[i].numpy()
        assert np.linalg.norm(m[:3, 3] - data.site(END_EFFECTOR).xpos) < POSITION_TOLERANCE
        assert np.abs(m[:3, :3] - data.site(END_EFFECTOR).xmat.reshape(3, 3)).max() < ROTATION_TOLERANCE


def test_end_effector_pose_is_batched_and_differentiable(chain):
    q = torch.zeros(2, 3, 7, dtype=torch.float64, requires_grad=True)
    position, rotation = end_effector_pose(chain, q)
    assert position.shape == (2, 3, 3) and rotation.shape == (2, 3, 3, 3)
    position.sum().backward()
    assert q.grad is not None and q.grad.abs().sum() > 0


def test_the_serial_product_is_pytorch_kinematics_forward_kinematics(chain):
    q = torch.rand(64, 7, dtype=torch.float64, generator=torch.Generator().manual_seed(0)) * 4 - 2
    expected = chain.forward_kinematics(q).get_matrix()
    position, rotation = end_effector_pose(chain, q)
    assert torch.allclose(position, expected[:, :3, 3], atol=1e-12)
    assert torch.allclose(rotation, expected[:, :3, :3], atol=1e-12)


def test_quaternion_is_mujocos_convention(robot, chain):
    model, data = robot
    data.qpos[:] = [0.3, -0.2, 0.5, -1.8, 0.4, 1.9, -0.6]
    mujoco.mj_kinematics(model, data)
    expected = np.zeros(4)
    mujoco.mju_mat2Quat(expected, data.site(END_EFFECTOR).xmat)
    _, rotation = end_effector_pose(chain, torch.tensor(data.qpos))
    got = quaternion(rotation).numpy()
    assert np.allclose(got, expected * np.sign(expected[0]), atol=1e-9)


def test_portable_mjcf_compiles_from_text_and_assets_alone():
    xml, assets = mjcf_with_assets(fr3_spec("fr3"))
    assert "meshdir" not in xml  # every mesh resolves through the assets
    model = mujoco.MjModel.from_xml_string(xml, assets=assets)
    assert model.nmesh == len(assets) and model.njnt == 7
