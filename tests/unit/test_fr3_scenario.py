"""FR3 problems: same start and target in ID and OOD, the sphere across the direct reach, bad commands named."""
import numpy as np
import pytest
import torch

from torch_proxpi.tasks.fr3.kinematics import fr3_chain
from torch_proxpi.tasks.fr3.scenario import FR3Scenario, ProblemSampler, check_commanded_pose

CONTROL_DT = 0.02


@pytest.fixture(scope="module")
def sampler():
    return ProblemSampler(FR3Scenario(), fr3_chain(torch.float64), CONTROL_DT)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ood_adds_only_the_sphere(sampler, seed):
    free, blocked = sampler.sample(seed, ood=False), sampler.sample(seed, ood=True)
    assert free.obstacle is None and blocked.obstacle is not None
    for a, b in ((free.start, blocked.start), (free.goal_position, blocked.goal_position),
                 (free.goal_quat, blocked.goal_quat)):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_blocks_the_direct_reach_but_clears_start_and_goal(sampler, seed):
    p = sampler.sample(seed, ood=True)
    sc, probe = sampler.scenario, sampler.probe
    centre = np.asarray(p.obstacle.centre)
    route = sampler.direct_reach(p.start, p.goal_configuration)
    assert min(probe.clearance(q, centre) for q in route) < 0  # the demonstrated motion runs into it
    assert probe.clearance(p.start, centre) >= sc.clearance
    assert probe.clearance(p.goal_configuration, centre) >= sc.clearance


def test_goal_configuration_reaches_the_commanded_pose(sampler):
    p = sampler.sample(3, ood=False)
    position, quat = sampler.probe.end_effector(p.goal_configuration)
    assert np.linalg.norm(position - p.goal_position) < 2e-3
    assert 2 * np.arccos(min(1.0, abs(quat @ p.goal_quat))) < 2e-2


def test_fixed_command_is_used_for_every_seed():
    scenario = FR3Scenario(goal_position=(0.5, 0.2, 0.45), goal_quat=(0.0, 1.0, 0.0, 0.0))
    sampler = ProblemSampler(scenario, fr3_chain(torch.float64), CONTROL_DT)
    p = sampler.sample(0, ood=False)
    assert np.allclose(p.goal_position, [0.5, 0.2, 0.45]) and np.allclose(p.goal_quat, [0, 1, 0, 0])


@pytest.mark.parametrize("kwargs, match", [
    (dict(goal_position=(1.2, 0.0, 0.4), goal_quat=(0.0, 1.0, 0.0, 0.0)),
     r"goal_position \(1.2, 0.0, 0.4\) is outside the FR3's reachable workspace.*within 0.86 m of the shoulder"),
    (dict(goal_position=(0.5, 0.0, -0.1), goal_quat=(0.0, 1.0, 0.0, 0.0)), "above the floor"),
    (dict(goal_position=(0.5, 0.0, 0.4), goal_quat=(0.0, 1.0, 0.0, 0.0), obstacle_centre=(0.52, 0.0, 0.4)),
     r"goal_position \(0.5, 0.0, 0.4\) is inside the obstacle.*move the target or the obstacle"),
    (dict(goal_position=(0.5, 0.0, 0.4), goal_quat=(0.0, 2.0, 0.0, 0.0)), "unit quaternion"),
])
def test_bad_commands_are_named_with_the_fix(kwargs, match):
    with pytest.raises(ValueError, match=match):
        check_commanded_pose(FR3Scenario(**kwargs))


def test_position_without_orientation_is_refused():
    with pytest.raises(ValueError, match="give both or neither"):
        FR3Scenario(goal_position=(0.5, 0.0, 0.4))


def test_unreachable_orientation_is_reported_with_its_reason():
    # in reach, but pointing the flange straight up from below the shoulder: IK never converges
    scenario = FR3Scenario(goal_position=(0.15, 0.0, 0.1), goal_quat=(1.0, 0.0, 0.0, 0.0), max_draws=5)
    sampler = ProblemSampler(scenario, fr3_chain(torch.float64), CONTROL_DT)
    with pytest.raises(RuntimeError, match=r"seed 0: no start/target pair.*rejections.*command a pose"):
        sampler.sample(0, ood=False)
