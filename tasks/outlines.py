"""Robot silhouettes in the plot plane, as polylines for the trajectory figure (pure numpy).

Every outline is [B, P, 2]: one polyline per problem (an outline of several pieces separates them
with NaN rows, which matplotlib's ``plot`` draws as breaks). The tasks store them in diagnostics.npz
under ``outline`` at the collision step (or the final step), so a reader sees what touched what.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _positive(name: str, values: Sequence[float], count: int) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != (count,) or not np.all(array > 0):
        raise ValueError(f"{name}: expected {count} positive lengths [m], got {values!r}")
    return array


def footprint_outline(pose, footprint: Sequence[float]) -> np.ndarray:
    """Closed rectangle of a planar base: pose [B, 3] (x, y, yaw), footprint (length, width) -> [B, 5, 2].

    The rectangle is centred on (x, y), its length along the heading (the body x axis); the first
    corner is repeated at the end so the line closes.
    """
    pose = np.asarray(pose, dtype=float)
    if pose.ndim != 2 or pose.shape[1] != 3:
        raise ValueError(f"pose: expected shape [B, 3] of (x, y, yaw), got {list(pose.shape)}")
    half_length, half_width = _positive("footprint", footprint, 2) / 2
    body = np.array([[half_length, half_width], [-half_length, half_width], [-half_length, -half_width],
                     [half_length, -half_width], [half_length, half_width]])  # [5, 2] in the body frame
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    rotation = np.stack((np.stack((c, -s), -1), np.stack((s, c), -1)), -2)  # [B, 2, 2], world <- body
    return pose[:, None, :2] + np.einsum("bij,pj->bpi", rotation, body)


def arm_outline(joint_angles, link_lengths: Sequence[float], base: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """Link chain of a planar serial arm: joint angles q [B, n] (relative, rad) -> [B, n + 1, 2].

    Rows are the base, each joint in turn and the end effector; link i points along q_1 + ... + q_i
    from the world x axis, as in the reach2d robot.
    """
    q = np.asarray(joint_angles, dtype=float)
    if q.ndim != 2:
        raise ValueError(f"joint_angles: expected shape [B, n], got {list(q.shape)}")
    lengths = _positive("link_lengths", link_lengths, q.shape[1])
    base = np.asarray(base, dtype=float)
    if base.shape != (2,):
        raise ValueError(f"base: expected (x, y), got {base.tolist()}")
    absolute = np.cumsum(q, axis=1)
    links = lengths[:, None] * np.stack((np.cos(absolute), np.sin(absolute)), -1)  # [B, n, 2]
    start = np.broadcast_to(base, (q.shape[0], 1, 2))
    return np.concatenate((start, start + np.cumsum(links, axis=1)), axis=1)

