"""reach2d: manipulator equations and twin against MuJoCo, costs, observation, scenario (fast)."""
import mujoco
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.planar_task import PlanarScene
from torch_proxpi.tasks.reach2d import Reach2DTask
from torch_proxpi.tasks.reach2d.cost import link_clearance
from torch_proxpi.tasks.reach2d.robot import joint_coordinates, reach2d_mjcf
from torch_proxpi.tasks.reach2d.task import TO_GOAL_UNIT

TWIN_TOLERANCE = 1e-9  # float64: the twin is the same semi-implicit Euler step on the same equations


@pytest.fixture(scope="module")
def task():
    return Reach2DTask()


@pytest.fixture(scope="module")
def plant(task):
    model = mujoco.MjModel.from_xml_string(reach2d_mjcf(task.robot, task.physics_dt, np.zeros((0, 3))))
    return model, mujoco.MjData(model)


def test_mass_matrix_and_bias_match_mujoco(task, plant):
    model, data = plant
    dyn = task.dynamics()
    rng = np.random.default_rng(1)
    for _ in range(5):
        data.qpos[:], data.qvel[:] = rng.uniform(-3, 3, 3), rng.uniform(-4, 4, 3)
        mujoco.mj_forward(model, data)
        full = np.zeros((3, 3))
        mujoco.mj_fullM(model, data, full)
        q, dq = torch.tensor(data.qpos)[None], torch.tensor(data.qvel)[None]
        assert np.allclose(dyn.mass_matrix(q)[0].numpy(), full, atol=1e-12)
        assert np.allclose(dyn.bias_force(q, dq)[0].numpy(), data.qfrc_bias, atol=1e-12)


def test_twin_reproduces_mujoco_over_a_20_step_horizon(task, plant):
    model, data = plant
    mujoco.mj_resetData(model, data)
    data.qpos[:] = [0.4, -1.0, 1.2]
    x = torch.tensor(np.concatenate((data.qpos, data.qvel)))
    dyn = task.dynamics()
    rng = np.random.default_rng(0)
    for u in rng.uniform(-1.5, 1.5, size=(20, 3)):  # beyond the bounds: both clamp
        data.ctrl[:] = u
        for _ in range(task.substeps):
            mujoco.mj_step(model, data)
        x = dyn.step(x, torch.tensor(u))
        assert np.abs(x.numpy() - np.concatenate((data.qpos, data.qvel))).max() < TWIN_TOLERANCE


def test_twin_is_batched_differentiable_and_keeps_dtype(task):
    x = torch.zeros(2, 5, 6)
    x[..., 1] = 0.5
    u = torch.full((2, 5, 3), 0.3, requires_grad=True)
    out = task.dynamics().step(x, u)
    assert out.shape == (2, 5, 6) and out.dtype == torch.float32
    out[..., 3:].sum().backward()
    assert torch.isfinite(u.grad).all() and u.grad.abs().sum() > 0


def test_joint_points_follow_the_links(task):
    pts = task.joint_points(torch.tensor([[np.pi / 2, -np.pi / 2, 0.0, 0, 0, 0]]))
    l1, l2, l3 = task.robot.link_lengths
    expected = torch.tensor([[[0, 0], [0, l1], [l2, l1], [l2 + l3, l1]]], dtype=pts.dtype)
    assert torch.allclose(pts, expected, atol=1e-6)


def test_link_clearance_covers_every_link(task):
    x, y = joint_coordinates(torch.zeros(3, 1, 1, 1), task.robot.link_lengths)  # links along +x to 0.9
    obstacle = torch.tensor([[[0.5, 0.2, 0.05]]])  # over link 2 (0.35 .. 0.65)
    d = link_clearance(x, y, obstacle, task.robot.link_radius)[0, :, 0, 0, 0]
    r = task.robot.link_radius
    assert d[1].item() == pytest.approx(0.2 - r - 0.05)
    assert d[0].item() > d[1].item() and d[2].item() > d[1].item()


def test_costs_are_per_problem_and_finite(task):
    B, K, T = 2, 4, 20
    state = torch.zeros(B, 6)
    actions = torch.zeros(B, K, T, 3)
    states = task.make_planning_model(None, "torch").rollout(state, actions)
    scene = PlanarScene(goal=torch.tensor([[0.9, 0.0], [0.0, 0.6]]), obstacles=torch.zeros(B, 0, 3))
    S = task.cost(state, states, actions, scene)
    assert S.shape == (B, K) and torch.isfinite(S).all()
    assert (S[1] > S[0]).all()  # the arm lies along +x: the second target is farther
    blocked = PlanarScene(scene.goal, torch.tensor([[[0.5, 0.0, 0.05]], [[5.0, 5.0, 0.05]]]))
    residual = task.residual_cost(state, states, actions, blocked)
    assert (residual[0] > 100).all() and (residual[1] == 0).all()


def test_observation_layout(task):
    state = torch.tensor([[0.0, 0.0, 0.0, 1.0, 2.0, 3.0]])
    obs = task.observation(state, PlanarScene(torch.tensor([[1.0, 0.5]]), torch.zeros(1, 0, 3)))
    assert obs.shape == (1, task.obs_dim)
    assert torch.allclose(obs[0, 6:9], torch.tensor([1.0, 2.0, 3.0]))
    assert torch.allclose(obs[0, 9:], torch.tensor([1.0 - task.robot.reach, 0.5]) / TO_GOAL_UNIT, atol=1e-5)
    with pytest.raises(ValueError, match=r"state, goal: expected \[..., 6\] and \[..., 2\]"):
        task.goal_observation(torch.zeros(1, 5), torch.zeros(1, 2))


def test_seed_gives_a_reachable_target_and_ood_cylinder_across_the_straight_route(task):
    (id_problem,), (ood_problem,) = task.problems([3], ood=False), task.problems([3], ood=True)
    assert np.array_equal(id_problem.start, ood_problem.start) and id_problem.obstacles.shape == (0, 3)
    pts = task.joint_points(torch.tensor(np.concatenate((ood_problem.goal_configuration, np.zeros(3)))))
    assert np.allclose(pts[-1].numpy(), ood_problem.goal)  # reachable: a configuration attains it
    start_ee = task.joint_points(torch.tensor(np.concatenate((ood_problem.start, np.zeros(3)))))[-1].numpy()
    (cx, cy, radius), = ood_problem.obstacles
    route = ood_problem.goal - start_ee
    normal = np.array([-route[1], route[0]]) / np.linalg.norm(route)
    midpoint = (start_ee + ood_problem.goal) / 2
    offset = (np.array([cx, cy]) - midpoint) @ normal
    assert np.isclose(abs(offset), radius - task.scenario.overlap)  # the route cuts `overlap` into it
    assert np.sign(offset) == np.sign(midpoint @ normal)  # the bulk lies on the side away from the base


def test_ood_cylinder_leaves_the_id_start_target_distribution_alone():
    default, other = Reach2DTask(), Reach2DTask(scenario={"obstacle_radius": 0.05, "overlap": 0.0})
    for a, b in zip(default.problems(range(20), ood=True), other.problems(range(20), ood=True)):
        assert np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal)


def test_wrong_action_shape_names_expected_and_actual(task):
    scene = PlanarScene(torch.zeros(2, 2), torch.zeros(2, 0, 3))
    with pytest.raises(ValueError, match=r"actions: expected shape \[B=2, K, T, nu=3\], got \[2, 4, 20\]"):
        task.cost(torch.zeros(2, 6), torch.zeros(2, 4, 20, 6), torch.zeros(2, 4, 20), scene)
    with pytest.raises(ValueError, match=r"states: expected shape \[B=2, K=4, T=20, nx=6\], got \[2, 4, 19, 6\]"):
        task.cost(torch.zeros(2, 6), torch.zeros(2, 4, 19, 6), torch.zeros(2, 4, 20, 3), scene)


def test_infeasible_scenario_is_reported():
    with pytest.raises(ValueError, match="feasible start/target"):
        Reach2DTask(scenario={"travel": [5.0, 6.0], "max_draws": 10}).problems([0], ood=True)
