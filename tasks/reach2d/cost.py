"""Batched reach2d cost: end-effector tracking, effort, joint speed and the link-obstacle term."""
from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from torch_proxpi.tasks.base import Scene
from torch_proxpi.tasks.geometry import clearance_penalty, segment_point_distance, smooth_norm
from torch_proxpi.tasks.reach2d.robot import Reach2DRobot, joint_points


@dataclass(frozen=True)
class Reach2DCostWeights:
    goal: float = 1.5  # per step, per metre of end-effector-to-target distance
    terminal: float = 6.0  # per metre of distance at the end of the horizon
    effort: float = 0.03  # per step, per squared normalised torque
    velocity: float = 0.015  # per step, per squared joint speed (rad/s)^2: settles the arm at the target
    obstacle: float = 600.0  # per step, per metre a link reaches into an inflated obstacle
    margin: float = 0.03  # [m] safety margin added to every obstacle's radius


def link_clearance(points: Tensor, obstacles: Tensor, link_radius: float) -> Tensor:
    """Signed distance between each link capsule and each circle: points [B, K, T, 4, 2],
    obstacles [B, M, 3] -> [B, K, T, 3, M] (negative: overlap)."""
    centre = obstacles[:, None, None, None, :, :2]  # [B, 1, 1, 1, M, 2]
    radius = obstacles[:, None, None, None, :, 2]
    d = segment_point_distance(points[..., :-1, None, :], points[..., 1:, None, :], centre)
    return d - link_radius - radius


def obstacle_cost(points: Tensor, scene: Scene, weights: Reach2DCostWeights, robot: Reach2DRobot) -> Tensor:
    """[B, K]: the only term the obstacle-free prior never saw (Residual-MPPI's residual cost)."""
    if scene.obstacles.shape[1] == 0:
        return points.new_zeros(points.shape[:2])
    clearance = link_clearance(points, scene.obstacles.to(points), robot.link_radius)
    return weights.obstacle * clearance_penalty(clearance, weights.margin).sum(dim=(-1, -2, -3))


def reach2d_cost(states: Tensor, actions: Tensor, scene: Scene, weights: Reach2DCostWeights,
                 robot: Reach2DRobot) -> Tensor:
    """S [B, K] of predicted states [B, K, T, 6] under actions [B, K, T, 3]."""
    points = joint_points(states[..., :3], robot.link_lengths)  # [B, K, T, 4, 2]
    distance = smooth_norm(points[..., -1, :] - scene.goal.to(states)[:, None, None, :])
    tracking = weights.goal * distance.sum(-1) + weights.terminal * distance[..., -1]
    effort = weights.effort * (actions * actions).sum(dim=(-1, -2))
    speed = weights.velocity * (states[..., 3:] ** 2).sum(dim=(-1, -2))
    return tracking + effort + speed + obstacle_cost(points, scene, weights, robot)
