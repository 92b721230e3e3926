"""Per-seed nav2d problems: random start pose and goal; in OOD a cylinder on the direct route."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Nav2DScenario:
    start_half_width: float = 1.0  # start (x, y) uniform in [-w, w]^2, yaw uniform in [-pi, pi)
    goal_distance: tuple[float, float] = (2.5, 3.5)  # [m] start-to-goal distance, uniform; direction uniform
    obstacle_radius: float = 0.3  # [m] OOD cylinder
    obstacle_fraction: float = 0.5  # where along the straight start-goal route the cylinder stands


@dataclass(frozen=True)
class Nav2DProblem:
    start: np.ndarray  # (x, y, yaw)
    goal: np.ndarray  # (x, y)
    obstacles: np.ndarray  # [M, 3] (x, y, radius); M = 0 in distribution


def sample_problem(scenario: Nav2DScenario, seed: int, ood: bool) -> Nav2DProblem:
    """Seed s gives the same start and goal in ID and OOD; OOD only adds the cylinder."""
    rng = np.random.default_rng(seed)
    w = scenario.start_half_width
    start = np.array([rng.uniform(-w, w), rng.uniform(-w, w), rng.uniform(-np.pi, np.pi)])
    distance = rng.uniform(*scenario.goal_distance)
    heading = rng.uniform(-np.pi, np.pi)
    goal = start[:2] + distance * np.array([np.cos(heading), np.sin(heading)])
    centre = start[:2] + scenario.obstacle_fraction * (goal - start[:2])
    obstacles = np.array([[*centre, scenario.obstacle_radius]]) if ood else np.zeros((0, 3))
    return Nav2DProblem(start, goal, obstacles)
