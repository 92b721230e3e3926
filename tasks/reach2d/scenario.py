"""Per-seed reach2d problems: random start configuration and reachable target; in OOD a cylinder
on the end effector's straight route that the arm must fold around."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from torch_proxpi.tasks.geometry import segment_point_distance
from torch_proxpi.tasks.reach2d.robot import Reach2DRobot, joint_coordinates, joint_points


@dataclass(frozen=True)
class Reach2DScenario:
    shoulder_range: tuple[float, float] = (-3.14159, 3.14159)  # q1 of start and goal configurations
    elbow_range: tuple[float, float] = (-2.2, 2.2)  # q2 and q3 of start and goal configurations
    travel: tuple[float, float] = (0.45, 0.9)  # [m] admissible start-to-target end-effector distance
    end_effector_radius: tuple[float, float] = (0.45, 0.75)  # [m] base distance of start and target
    #   end effectors: away from full extension, so the detour around the cylinder stays short
    obstacle_radius: float = 0.08  # [m] OOD cylinder
    obstacle_fraction: float = 0.5  # where along the straight end-effector route the cylinder stands
    clearance: float = 0.05  # [m] free space between the cylinder and the arm at start and at the goal
    passage: float = 0.12  # [m] free space between the cylinder and the circle the elbow sweeps, so
    #                        the arm can fold and pass inside the cylinder
    max_draws: int = 10_000  # rejection-sampling budget per seed


@dataclass(frozen=True)
class Reach2DProblem:
    start: np.ndarray  # start joint angles q [3]
    goal: np.ndarray  # target (x, y) of the end effector
    obstacles: np.ndarray  # [M, 3] (x, y, radius); M = 0 in distribution
    goal_configuration: np.ndarray  # one collision-free q reaching the target (not shown to controllers)


def _link_clearance(q: np.ndarray, robot: Reach2DRobot, centre: np.ndarray, radius: float) -> float:
    x, y = joint_coordinates(torch.from_numpy(q), robot.link_lengths)
    d = segment_point_distance(x[:-1], y[:-1], x[1:], y[1:], float(centre[0]), float(centre[1]))
    return float(d.min()) - robot.link_radius - radius


def sample_problem(scenario: Reach2DScenario, robot: Reach2DRobot, seed: int, ood: bool) -> Reach2DProblem:
    """Seed s gives the same start and target in ID and OOD; OOD only adds the cylinder.

    Draws (start, goal) configuration pairs until the target is far enough, both end effectors lie
    in the ``end_effector_radius`` annulus, both configurations
    clear the cylinder at the route's ``obstacle_fraction`` point, and the cylinder stays ``passage``
    away from the circle the elbow sweeps (so a fold-and-swing detour exists).
    """
    rng = np.random.default_rng(seed)
    r = scenario.obstacle_radius
    for _ in range(scenario.max_draws):
        q = np.stack([np.array([rng.uniform(*scenario.shoulder_range), rng.uniform(*scenario.elbow_range),
                                rng.uniform(*scenario.elbow_range)]) for _ in range(2)])
        ends = joint_points(torch.from_numpy(q), robot.link_lengths)[:, -1].numpy()
        travel = np.linalg.norm(ends[1] - ends[0])
        radii = np.linalg.norm(ends, axis=-1)
        low, high = scenario.end_effector_radius
        if not (scenario.travel[0] <= travel <= scenario.travel[1] and low <= radii.min() and radii.max() <= high):
            continue
        centre = ends[0] + scenario.obstacle_fraction * (ends[1] - ends[0])
        elbow_gap = np.linalg.norm(centre) - r - robot.link_lengths[0] - robot.link_radius
        if elbow_gap < scenario.passage:
            continue
        if min(_link_clearance(qi, robot, centre, r) for qi in q) < scenario.clearance:
            continue
        obstacles = np.array([[*centre, r]]) if ood else np.zeros((0, 3))
        return Reach2DProblem(q[0], ends[1], obstacles, q[1])
    raise ValueError(f"scenario: expected a feasible start/target within max_draws={scenario.max_draws} "
                     f"for seed {seed}, found none; loosen travel, end_effector_radius, clearance, passage or obstacle_radius")
