"""The FR3 task on the platform contract: sensor layout, holding nominal, cost, progress, bad input."""
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.fr3 import FR3ObstacleTask
from torch_proxpi.tasks.fr3.model_spec import SENSORS, sensor_slices
from torch_proxpi.tasks.fr3.scenario import FR3Scenario

SEEDS = [0, 1]


@pytest.fixture(scope="module")
def task():
    return FR3ObstacleTask()


@pytest.fixture(scope="module")
def ood_env(task):
    env = task.make_env(SEEDS, ood=True)
    yield env
    env.close()


def test_sensor_layout_is_the_one_the_cost_reads(task, ood_env):
    free = task.compile(task.problems([0], ood=False)[0], task.planning)
    blocked = ood_env.models[0]
    for model, names in ((free, ("ee_pos", "ee_quat", "floor_contact")), (blocked, tuple(SENSORS))):
        slices = sensor_slices(model)
        for name in names:
            found = [s for k, s in slices.items() if k.startswith(name)]
            assert (found[0].start, found[-1].stop) == (SENSORS[name].start, SENSORS[name].stop)


def test_each_seed_has_its_own_obstacle_and_the_scene_lists_it(task, ood_env):
    assert ood_env.models[0] is not ood_env.models[1]
    spheres = ood_env.scene.obstacles
    assert spheres.shape == (2, 1, 4) and not torch.equal(spheres[0], spheres[1])
    assert task.make_env(SEEDS, ood=False).scene.obstacles.shape == (2, 0, 4)


def test_planning_model_is_coarser_than_the_plant(task, ood_env):
    model = task.make_planning_model(ood_env, "mujoco")
    try:
        assert model.models[0].opt.timestep == 0.01 and ood_env.models[0].opt.timestep == 0.002
        assert model.substeps == 2 and ood_env.substeps == 10
    finally:
        model.close()


def test_initial_nominal_holds_the_start_posture(task, ood_env):
    state = ood_env.reset()
    nominal = task.initial_nominal(state, 20)
    assert nominal.shape == (2, 20, 7)
    assert torch.allclose(nominal[:, 0], task.layout.qpos(state)) and torch.allclose(nominal[:, -1], nominal[:, 0])


def test_cost_prefers_the_direct_reach_in_free_space_and_the_detour_around_the_sphere(task, ood_env):
    state = ood_env.reset()
    model = task.make_planning_model(ood_env, "mujoco")
    try:
        hold = task.initial_nominal(state, 20)
        problems = [task.problem(s, ood=True) for s in SEEDS]
        goal = torch.tensor(np.stack([p.goal_configuration for p in problems]), dtype=hold.dtype)
        # halfway along the direct reach the arm is inside the sphere
        middle = torch.lerp(hold, goal[:, None].expand_as(hold), 0.5)
        candidates = torch.stack((hold, middle), dim=1)
        costs = task.cost(state, model.rollout(state, candidates), candidates, ood_env.scene)
        residual = task.residual_cost(state, model.rollout(state, candidates), candidates, ood_env.scene)
        assert (residual[:, 1] > residual[:, 0]).all()  # only the obstacle term tells them apart
        assert (costs[:, 1] > costs[:, 0]).all()
    finally:
        model.close()


def test_progress_reads_the_trace_and_zeroes_a_collision(task):
    env = task.make_env([0], ood=True)
    state = env.reset()
    problem = task.problem(0, ood=True)
    route = task.sampler.direct_reach(problem.start, problem.goal_configuration)
    for q in route:  # the direct reach runs into the sphere
        state = env.step(torch.tensor(q[None], dtype=state.dtype))
    trace = env.trace()
    assert trace.collided.item() and task.progress(trace, env.scene).item() == 0.0


def test_action_bounds_are_the_joint_limits(task):
    low, high = task.action_bounds()
    assert low.shape == high.shape == (7,) and (low < high).all()
    assert high[3] == pytest.approx(-0.1518) and low[5] == pytest.approx(0.5445)


def test_prior_parameters_hold_what_the_demonstrations_depend_on(task):
    parameters = task.prior_parameters()
    assert set(parameters) == {"control_dt", "plant", "scenario", "reach"}
    assert parameters["scenario"]["posture_spread"] == list(FR3Scenario().posture_spread)


def test_a_bad_command_is_refused_when_the_task_is_built():
    with pytest.raises(ValueError, match=r"goal_position \(1.5, 0.0, 0.3\) is outside the FR3's reachable workspace"):
        FR3ObstacleTask(scenario={"goal_position": [1.5, 0.0, 0.3], "goal_quat": [0.0, 1.0, 0.0, 0.0]})


def test_a_missing_menagerie_model_names_menagerie_root(monkeypatch, tmp_path):
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="MENAGERIE_ROOT"):
        FR3ObstacleTask()
