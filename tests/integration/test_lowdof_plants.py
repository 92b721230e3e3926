"""The low-DoF MuJoCo plants: twin and mujoco.rollout against the Env, the OOD obstacle on the
direct route (seen through MuJoCo contacts), sticky collisions and the recorded trajectory."""
import mujoco
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.nav2d import Nav2DTask
from torch_proxpi.tasks.reach2d import Reach2DTask

pytestmark = pytest.mark.integration

SEEDS = list(range(8))
TWIN_TOLERANCE = 1e-6  # float64 twin vs MuJoCo after 20 control steps (both are the same Euler steps)
ROLLOUT_TOLERANCE = 1e-9  # mujoco.rollout vs stepping the Env: the same MuJoCo models and steps


@pytest.fixture(scope="module", params=[Nav2DTask, Reach2DTask], ids=["nav2d", "reach2d"])
def task(request):
    return request.param()


def plant_states(env):
    """The plants' exact float64 (qpos, qvel); Env.state() is rounded to the default dtype."""
    return torch.from_numpy(np.stack([np.concatenate((d.qpos, d.qvel)) for d in env.datas]))


def random_controls(task, T=20, seed=0):
    low, high = task.action_bounds()
    g = torch.Generator().manual_seed(seed)
    return (low + (high - low) * torch.rand(len(SEEDS), T, task.action_dim, generator=g)).double()


def test_twin_tracks_the_plant_over_a_20_step_horizon(task):
    env = task.make_env(SEEDS, ood=False)
    env.reset()
    x = plant_states(env)
    controls = random_controls(task)
    predicted = task.make_planning_model(env, "torch").rollout(x, controls[:, None])[:, 0]
    executed = torch.stack([env.step(controls[:, t]) for t in range(controls.shape[1])], dim=1)
    # The Env reports the default dtype (float32): compare at that precision.
    assert (predicted.float() - executed).abs().max() < 1e-4
    twin = task.dynamics()
    xs = x
    for t in range(controls.shape[1]):
        xs = twin.step(xs, controls[:, t])
    assert (xs - plant_states(env)).abs().max() < TWIN_TOLERANCE


@pytest.mark.parametrize("ood", [False, True])
def test_mujoco_backend_matches_stepping_the_env(task, ood):
    env = task.make_env(SEEDS, ood=ood)
    env.reset()
    x = plant_states(env)
    controls = random_controls(task, seed=1)
    with task.make_planning_model(env, "mujoco") as model:
        predicted = model.rollout(x, controls[:, None].expand(-1, 3, -1, -1))
    assert predicted.shape == (len(SEEDS), 3, 20, task.state_dim)
    assert (predicted[:, 0] - predicted[:, 2]).abs().max() == 0  # the K copies agree
    for t in range(controls.shape[1]):
        env.step(controls[:, t])
    assert (predicted[:, 0, -1] - plant_states(env)).abs().max() < ROLLOUT_TOLERANCE


def nav_straight_commands(task, env, speed=0.8):
    """Body-frame velocity pointing at the goal from the start pose, yaw held."""
    start = env.state()[:, :3].double()
    direction = env.scene.goal.double() - start[:, :2]
    direction = direction / direction.norm(dim=-1, keepdim=True)
    c, s = torch.cos(start[:, 2]), torch.sin(start[:, 2])
    body = torch.stack((c * direction[:, 0] + s * direction[:, 1], -s * direction[:, 0] + c * direction[:, 1]), -1)
    return torch.cat((speed * body, torch.zeros(len(body), 1, dtype=body.dtype)), dim=-1)


def test_nav2d_straight_route_collides_only_with_the_ood_cylinder():
    task = Nav2DTask()
    for ood in (False, True):
        env = task.make_env(SEEDS, ood=ood)
        env.reset()
        command = nav_straight_commands(task, env)
        distance = (env.scene.goal.double() - env.state()[:, :2].double()).norm(dim=-1)
        steps = int(np.ceil(distance.max().item() / (0.8 * task.control_dt))) + 10
        for _ in range(steps):
            env.step(command)
        assert env.collided().all().item() is ood


def reach_straight_sweep_contacts(task, env, n=60):
    """Kinematic sweep of the end effector along the straight line to the target (resolved-rate
    IK from the start configuration); whether each seed's arm touches an obstacle in MuJoCo."""
    touched = []
    for b, (model, data) in enumerate(zip(env.models, env.datas)):
        q = env.state()[b, :3].double()
        start = task.joint_points(torch.cat((q, torch.zeros(3, dtype=q.dtype))))[-1]
        goal = env.scene.goal[b].double()
        hit = False
        for s in np.linspace(0, 1, n + 1)[1:]:
            for _ in range(5):  # Gauss-Newton on the end-effector position
                def ee(qq):
                    return task.joint_points(torch.cat((qq, torch.zeros(3, dtype=qq.dtype))))[-1]
                J = torch.autograd.functional.jacobian(ee, q)
                err = start + s * (goal - start) - ee(q)
                q = q + J.T @ torch.linalg.solve(J @ J.T + 1e-6 * torch.eye(2, dtype=q.dtype), err)
            data.qpos[:] = q.numpy()
            mujoco.mj_forward(model, data)
            hit |= env._touches_obstacle(data)
        touched.append(hit)
    return touched


def test_reach2d_straight_route_collides_only_with_the_ood_cylinder():
    task = Reach2DTask()
    for ood in (False, True):
        env = task.make_env(SEEDS, ood=ood)
        env.reset()
        touched = reach_straight_sweep_contacts(task, env)
        assert all(touched) if ood else not any(touched)


def test_collision_is_detected_from_contacts_and_sticky():
    task = Nav2DTask()
    env = task.make_env([0], ood=True)
    env.reset()
    command = nav_straight_commands(task, env)
    while not env.collided().item():
        env.step(command)
        assert env.trace().steps < 60, "never reached the cylinder"
    for _ in range(30):
        env.step(-command)  # back away: the flag stays
    assert env.datas[0].ncon == 0 and env.collided().item()
    trace = env.trace()
    assert 0 < trace.collision_step.item() < trace.steps - 29
    env.reset()
    assert not env.collided().item()


def test_env_records_the_executed_trajectory(task):
    env = task.make_env(SEEDS[:3], ood=True)
    x0 = env.reset()
    for _ in range(4):
        env.step(torch.zeros(3, task.action_dim))
    trace = env.trace()
    assert trace.signals["positions"].shape == (3, 5, 2)
    assert trace.states.shape == (3, 5, task.state_dim)
    assert torch.equal(trace.states[:, 0], x0)
    errors = task.position_errors(trace, env.scene)
    assert errors.shape == (3, 5) and (errors[:, 0] > 0).all()
    assert torch.allclose(task.position_error(env), errors[:, -1])
    assert task.progress(trace, env.scene).shape == (3,)
    with pytest.raises(ValueError, match="finite controls"):
        env.step(torch.full((3, task.action_dim), float("nan")))
    with pytest.raises(ValueError, match=r"action: expected shape \[B=3, nu=3\], got \[3, 2\]"):
        env.step(torch.zeros(3, 2))
