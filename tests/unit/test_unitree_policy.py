"""ONNX -> torch policies, the observation builder and the locomotion prior's protocol."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch
from torch import nn

from torch_proxpi.contract.prior import episode_info
from torch_proxpi.priors.unitree import LocomotionPrior, load_onnx_mlp, locomotion_prior, projected_gravity, read_deploy
from torch_proxpi.priors.unitree.policy_files import policy_dir
from torch_proxpi.tasks.unitree import G1, GO2, QPOS_OFFSET, robot_model

ROBOTS = (GO2, G1)
torch.set_num_threads(1)


def files(robot):
    folder = policy_dir(robot.policy_folder)
    return folder / "policy.onnx", read_deploy(folder / "deploy.yaml")


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_torch_rebuild_matches_onnxruntime(robot):
    ort = pytest.importorskip("onnxruntime")
    onnx_file, deploy = files(robot)
    net = load_onnx_mlp(onnx_file)
    assert (net.input_size, net.output_size) == (deploy.observation_size, deploy.num_joints)
    session = ort.InferenceSession(str(onnx_file), providers=["CPUExecutionProvider"])
    name = session.get_inputs()[0].name
    x = np.random.default_rng(0).normal(0.0, 1.0, (32, net.input_size)).astype(np.float32)
    reference = np.concatenate([session.run(None, {name: row[None]})[0] for row in x])  # the export's batch is 1
    with torch.no_grad():
        ours = net(torch.from_numpy(x)).numpy()
    assert np.abs(ours - reference).max() < 5e-5


def write_onnx(path, op_type: str = "Relu", inputs: int = 45, outputs: int = 12):
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    rng = np.random.default_rng(0)
    w = numpy_helper.from_array(rng.normal(size=(outputs, inputs)).astype(np.float32), "w")
    b = numpy_helper.from_array(np.zeros(outputs, np.float32), "b")
    graph = helper.make_graph(
        [helper.make_node("Gemm", ["obs", "w", "b"], ["h"], transB=1), helper.make_node(op_type, ["h"], ["actions"])],
        "policy", [helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, inputs])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, outputs])], [w, b])
    onnx.save(helper.make_model(graph), str(path))
    return path


def test_unsupported_operator_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="unsupported ONNX operator 'Softplus'"):
        load_onnx_mlp(write_onnx(tmp_path / "p.onnx", "Softplus"))


def test_policy_whose_input_does_not_fit_the_observation_is_refused(tmp_path):
    net = load_onnx_mlp(write_onnx(tmp_path / "p.onnx", inputs=44))
    _, deploy = files(GO2)
    with pytest.raises(ValueError, match="takes 44 inputs, .* builds an observation of 45"):
        LocomotionPrior(net, deploy, robot_model(GO2), horizon=4)


def test_policy_whose_output_does_not_fit_the_joints_is_refused(tmp_path):
    net = load_onnx_mlp(write_onnx(tmp_path / "p.onnx", outputs=29))
    _, deploy = files(GO2)
    with pytest.raises(ValueError, match="outputs 29 actions, .* has 12 joints"):
        LocomotionPrior(net, deploy, robot_model(GO2), horizon=4)


def random_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def test_projected_gravity_is_gravity_in_the_base_frame():
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = random_quat(rng)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, q)
        expected = R.reshape(3, 3).T @ [0.0, 0.0, -1.0]
        np.testing.assert_allclose(projected_gravity(torch.tensor(q)).numpy(), expected, atol=1e-12)


class ZeroPolicy(nn.Module):
    """A linear policy with zero weights (its output: the bias) that says its sizes like an OnnxMLP."""

    def __init__(self, input_size: int, output_size: int):
        super().__init__()
        self.input_size, self.output_size = input_size, output_size
        self.layer = nn.Linear(input_size, output_size)
        nn.init.zeros_(self.layer.weight)
        nn.init.zeros_(self.layer.bias)

    def forward(self, obs):
        return self.layer(obs)


def moving_state(robot, rng):
    """A standing state with random base orientation and random velocities, [1, nx] float64."""
    rm = robot_model(robot)
    state = rm.standing_state()
    state[QPOS_OFFSET + 3:QPOS_OFFSET + 7] = random_quat(rng)
    state[QPOS_OFFSET + rm.joint_qpos] += rng.normal(0.0, 0.1, rm.nu)
    state[QPOS_OFFSET + rm.model.nq:] = rng.normal(0.0, 1.0, rm.model.nv)
    return torch.tensor(state)[None]


def test_go2_observation_terms_come_from_the_state_in_policy_order():
    rng = np.random.default_rng(2)
    rm = robot_model(GO2)
    prior = locomotion_prior(GO2, horizon=3, command=(0.5, -0.1, 0.2)).double()
    prior.reset(1, [0])
    state = moving_state(GO2, rng)
    last_action = torch.tensor(rng.normal(size=(1, 12)))
    obs = prior.observation(state, last_action)[0].numpy()
    s = state[0].numpy()
    nq = rm.model.nq
    np.testing.assert_allclose(obs[0:3], 0.2 * s[QPOS_OFFSET + nq + 3:QPOS_OFFSET + nq + 6])
    np.testing.assert_allclose(obs[3:6], projected_gravity(state[0, QPOS_OFFSET + 3:QPOS_OFFSET + 7]).numpy())
    np.testing.assert_allclose(obs[6:9], [0.5, -0.1, 0.2])
    fr_hip = rm.actuator_joints.index("FR_hip_joint")  # policy joint 1
    assert obs[9 + 1] == pytest.approx(s[QPOS_OFFSET + rm.joint_qpos[fr_hip]] - (-0.1))
    assert obs[21 + 1] == pytest.approx(0.05 * s[QPOS_OFFSET + nq + rm.joint_qvel[fr_hip]])
    np.testing.assert_allclose(obs[33:45], last_action[0].numpy())


def test_g1_history_is_term_by_term_oldest_first_and_filled_at_reset():
    rng = np.random.default_rng(3)
    prior = locomotion_prior(G1, horizon=3).double()
    prior.reset(1, [0])
    first, second = moving_state(G1, rng), moving_state(G1, rng)
    a0, a1 = torch.zeros(1, 29), torch.ones(1, 29)
    obs0 = prior.observation(first, a0)[0]
    obs1 = prior.observation(second, a1)[0]
    ang0 = 0.2 * first[0, QPOS_OFFSET + 36 + 3:QPOS_OFFSET + 36 + 6]
    ang1 = 0.2 * second[0, QPOS_OFFSET + 36 + 3:QPOS_OFFSET + 36 + 6]
    torch.testing.assert_close(obs0[:15].reshape(5, 3), ang0.expand(5, 3))  # filled with the first frame
    torch.testing.assert_close(obs1[:15].reshape(5, 3), torch.stack([ang0] * 4 + [ang1]))  # newest last
    last_action = obs1[480 - 5 * 29:].reshape(5, 29)
    torch.testing.assert_close(last_action, torch.cat([a0.double().expand(4, 29), a1.double()]))
    prior.reset(1, [0])
    torch.testing.assert_close(prior.observation(second, a1)[0][:15].reshape(5, 3), ang1.expand(5, 3))


def zero_policy_prior(robot, horizon=5):
    _, deploy = files(robot)
    return LocomotionPrior(ZeroPolicy(deploy.observation_size, deploy.num_joints), deploy, robot_model(robot), horizon)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_prior_holds_the_policy_target_over_the_horizon_in_actuator_order(robot):
    prior = zero_policy_prior(robot, horizon=7)
    prior.reset(3, [0, 1, 2])
    state = torch.as_tensor(robot_model(robot).standing_state(), dtype=torch.float32).expand(3, -1)
    U = prior(state, None)
    assert U.shape == (3, 7, robot_model(robot).nu)
    # a zero raw action is the default joint position, which is the standing pose in actuator order
    expected = torch.tensor(robot_model(robot).standing_ctrl, dtype=torch.float32)
    torch.testing.assert_close(U, expected.expand(3, 7, -1))


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_prior_implements_the_protocol_and_names_its_files(robot):
    from torch_proxpi.contract.prior import Prior, has_episode_memory

    prior = locomotion_prior(robot, horizon=40)
    assert isinstance(prior, Prior)
    assert (prior.horizon, prior.action_dim) == (40, robot_model(robot).nu)
    assert [p.name for p in prior.source_files] == ["policy.onnx", "deploy.yaml"]
    assert has_episode_memory(prior)  # its observation holds the last action: fine-tuning's replay refuses it


def test_real_policy_output_is_offset_plus_quarter_raw_in_actuator_order():
    onnx_file, deploy = files(GO2)
    prior = locomotion_prior(GO2, horizon=2)
    prior.reset(1, [0])
    state = moving_state(GO2, np.random.default_rng(4)).float()
    U = prior(state)
    raw = prior._last_action[0]
    policy_target = torch.as_tensor(deploy.action_offset, dtype=torch.float32) + 0.25 * raw
    rm = robot_model(GO2)
    for i, joint in enumerate(deploy.policy_joints(GO2.sdk_joints)):
        assert float(U[0, 0, rm.actuator_joints.index(joint)].detach()) == pytest.approx(float(policy_target[i]), abs=1e-6)


def test_non_finite_output_holds_the_last_valid_target_and_is_counted():
    prior = locomotion_prior(GO2, horizon=4)
    prior.reset(2, [0, 1])
    rng = np.random.default_rng(5)
    state = torch.cat([moving_state(GO2, rng), moving_state(GO2, rng)]).float()
    first = prior(state)
    broken = state.clone()
    broken[1, QPOS_OFFSET + 19 + 3] = float("nan")  # a NaN angular velocity: the policy outputs NaN for problem 1
    second = prior(broken)
    assert torch.isfinite(second).all()
    torch.testing.assert_close(second[1], first[1])
    assert not torch.equal(second[0], first[0])
    assert prior.nan_steps.tolist() == [0, 1]
    assert episode_info(prior) == {"nan_steps": [0, 1]}  # what results.json records as prior_info
    prior.reset(1, [0])
    held = prior(broken[1:])  # NaN from the first step on: the standing targets
    torch.testing.assert_close(held[0, 0], torch.tensor(robot_model(GO2).standing_ctrl, dtype=torch.float32))
    assert prior.nan_steps.tolist() == [1]


def test_gradients_reach_the_policy_parameters():
    prior = locomotion_prior(G1, horizon=3)
    prior.reset(1, [0])
    U = prior(moving_state(G1, np.random.default_rng(6)).float())
    U.square().sum().backward()
    grads = [p.grad for p in prior.policy.parameters()]
    assert all(g is not None for g in grads) and any(g.abs().sum() > 0 for g in grads)


def test_prior_runs_in_the_controllers_dtype():
    prior = locomotion_prior(GO2, horizon=2).double()
    prior.reset(1, [0])
    U = prior(moving_state(GO2, np.random.default_rng(7)))
    assert U.dtype == torch.float64


def test_forward_before_reset_and_wrong_state_size_are_named():
    prior = zero_policy_prior(GO2)
    state = torch.as_tensor(robot_model(GO2).standing_state(), dtype=torch.float32)[None]
    with pytest.raises(ValueError, match="reset"):
        prior(state)
    prior.reset(1, [0])
    with pytest.raises(ValueError, match=r"state: expected shape \[B=1, nx=38\], got \[1, 37\]"):
        prior(state[:, 1:])


def test_history_of_some_problems_restarts_and_commands_can_differ_per_problem():
    rng = np.random.default_rng(8)
    prior = locomotion_prior(G1, horizon=1).double()
    builder = prior.observation
    builder.reset()
    states = [torch.cat([moving_state(G1, rng), moving_state(G1, rng)]) for _ in range(3)]
    actions = torch.zeros(2, 29, dtype=torch.float64)
    commands = torch.tensor([[0.5, 0.0, 0.0], [-0.2, 0.1, 0.3]], dtype=torch.float64)
    builder(states[0], actions, commands)
    builder(states[1], actions, commands)
    builder.reset(torch.tensor([False, True]))
    obs = builder(states[2], actions, commands)

    def ang(k, b):
        return 0.2 * states[k][b, QPOS_OFFSET + 36 + 3:QPOS_OFFSET + 36 + 6]

    torch.testing.assert_close(obs[0, :15].reshape(5, 3), torch.stack([ang(0, 0)] * 3 + [ang(1, 0), ang(2, 0)]))
    torch.testing.assert_close(obs[1, :15].reshape(5, 3), ang(2, 1).expand(5, 3))
    torch.testing.assert_close(obs[:, 30:45].reshape(2, 5, 3), commands[:, None].expand(2, 5, 3))
