"""The direct reach: a goal configuration from IK, then a minimum-jerk joint-space motion to it.

It is both the demonstration the flow prior is trained on and the route the OOD obstacle obstructs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytorch_kinematics as pk
import torch

from torch_proxpi.tasks.fr3.kinematics import rotation_matrix


@dataclass(frozen=True)
class ReachProfile:
    peak_speed: float = 1.0  # [rad/s] fastest joint's peak speed along the motion
    min_duration: float = 1.0  # [s]
    max_duration: float = 3.0  # [s]

    def duration(self, q_start: np.ndarray, q_goal: np.ndarray) -> float:
        # a minimum-jerk profile peaks at 1.875 times its mean speed
        travel = float(np.abs(q_goal - q_start).max())
        return float(np.clip(1.875 * travel / self.peak_speed, self.min_duration, self.max_duration))


def minimum_jerk(q_start: np.ndarray, q_goal: np.ndarray, duration: float, dt: float, steps: int) -> np.ndarray:
    """[steps, 7] joint targets at t = dt, 2 dt, ...: the minimum-jerk motion, then holding the goal."""
    s = np.clip(dt * np.arange(1, steps + 1) / duration, 0.0, 1.0)[:, None]
    return q_start + (q_goal - q_start) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def solve_ik(chain: pk.SerialChain, position: np.ndarray, quat: np.ndarray, q_near: np.ndarray,
             rng: np.random.Generator, retries: int = 8, perturbation: float = 0.3,
             iterations: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """Goal configurations for poses position [N, 3], quat [N, 4] (w, x, y, z), each the converged IK
    solution nearest q_near [N, 7]; IK starts from q_near and ``retries - 1`` perturbations of it.

    Returns (q [N, 7], converged [N] bool); q is q_near where IK did not converge.
    """
    n = len(position)
    dtype = chain.low.dtype
    start = np.repeat(q_near[:, None], retries, axis=1)
    start[:, 1:] += perturbation * rng.standard_normal((n, retries - 1, q_near.shape[-1]))
    start = np.clip(start, chain.low.numpy(), chain.high.numpy())
    initial = torch.as_tensor(start, dtype=dtype)
    ik = pk.PseudoInverseIK(chain, retry_configs=initial[0], max_iterations=iterations,
                            early_stopping_no_improvement=None)
    ik.initial_config = initial  # one set of starts per problem: solve() takes [N, retries, 7]
    pos = torch.as_tensor(position, dtype=dtype)
    goal = pk.Transform3d(pos=pos, rot=rotation_matrix(torch.as_tensor(quat, dtype=dtype)), dtype=dtype)
    solution = ik.solve(goal)
    q = solution.solutions.numpy()
    converged = solution.converged.numpy()
    distance = np.where(converged, np.linalg.norm(q - q_near[:, None], axis=-1), np.inf)
    best = distance.argmin(axis=1)
    ok = converged.any(axis=1)
    chosen = q[np.arange(n), best]
    return np.where(ok[:, None], chosen, q_near), ok
