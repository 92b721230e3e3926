"""Torch twin of the nav2d plant: one control period of MuJoCo's Euler steps, in closed form."""
from __future__ import annotations

import torch
from torch import Tensor

from torch_proxpi.tasks.nav2d.robot import Nav2DRobot

STATE_DIM = 6  # (x, y, yaw, vx, vy, yaw_rate): MuJoCo's (qpos, qvel), velocities in the world frame
ACTION_DIM = 3  # (v_x, v_y, omega): commanded velocities in the body frame


class Nav2DDynamics:
    """x' = f(x, u) for a command held over ``substeps`` Euler steps of length ``physics_dt``.

    MuJoCo's Euler step with the body-frame velocity servos is, per sub-step j,
        w_{j+1} = w_j + (1 - a_w)(omega - w_j),   yaw_{j+1} = yaw_j + h w_{j+1},
        v_{j+1} = v_j + (1 - a)(R(yaw_j) u - v_j),  p_{j+1} = p_j + h v_{j+1},
    with a = 1 - h kv / m. The yaw recursion does not involve the position, so every sub-step's yaw is
    linear in (yaw, omega, w); the linear recursion then sums to two weighted sums of R(yaw_j). A
    whole control period is a few tensor ops instead of ``substeps`` Python iterations, and it
    reproduces MuJoCo to rounding.
    """

    def __init__(self, robot: Nav2DRobot, physics_dt: float, substeps: int):
        self.robot = robot
        self.physics_dt = physics_dt
        self.substeps = substeps
        kv, kw = robot.gains
        h, n = physics_dt, substeps
        a, aw = 1.0 - h * kv / robot.mass, 1.0 - h * kw / robot.yaw_inertia
        j = torch.arange(n + 1, dtype=torch.float64)
        g_w = aw * (1.0 - aw**j) / (1.0 - aw)  # sum_{i=1..j} a_w^i
        # Rows map (yaw, omega, w) to the yaw at the start of sub-steps 0..n-1, then to (yaw_n, w_n).
        yaw_j = torch.stack((torch.ones(n + 1, dtype=torch.float64), h * (j - g_w), h * g_w))
        end_rate = torch.tensor([0.0, 1.0 - aw**n, aw**n], dtype=torch.float64)
        self._angular = torch.cat((yaw_j, end_rate[:, None]), dim=1).T.contiguous()  # [n + 2, 3]
        jj = j[:n]
        # Columns weight R(yaw_j) u into the velocity and the position after the period.
        self._weights = torch.stack(((1.0 - a) * a ** (n - 1 - jj), h * (1.0 - a ** (n - jj))))  # [2, n]
        self._vel_decay = a**n
        self._pos_from_vel = h * a * (1.0 - a**n) / (1.0 - a)  # h sum_{k=1..n} a^k
        self._high = torch.tensor([robot.max_speed, robot.max_speed, robot.max_yaw_rate], dtype=torch.float64)
        self._cache: dict[tuple, tuple[Tensor, Tensor, Tensor]] = {}

    def step(self, state: Tensor, action: Tensor) -> Tensor:
        angular, weights, high = self._constants(state)
        n = self.substeps
        lead = state.shape[:-1]
        # Feature-major [6, N] rows: every op below runs on long contiguous rows, which is what keeps
        # a [B, K] batch cheap on a CPU (a short trailing axis defeats vectorisation).
        x, y, yaw, vx, vy, w = state.reshape(-1, STATE_DIM).T.contiguous()
        ux, uy, omega = torch.clamp(action.reshape(-1, ACTION_DIM), -high, high).T.contiguous()  # as MuJoCo clamps ctrl
        yaws = angular @ torch.stack((yaw, omega, w))  # [n + 2, N]: the sub-steps' yaw, then yaw_n, w_n
        cos_sums = weights @ torch.cos(yaws[:n])  # [2, N]: sum_j c_j cos(yaw_j) for (velocity, position)
        sin_sums = weights @ torch.sin(yaws[:n])
        (cv, cp), (sv, sp) = cos_sums, sin_sums
        k, decay = self._pos_from_vel, self._vel_decay
        out = torch.stack((x + k * vx + cp * ux - sp * uy, y + k * vy + sp * ux + cp * uy, yaws[n],
                           decay * vx + cv * ux - sv * uy, decay * vy + sv * ux + cv * uy, yaws[n + 1]), dim=-1)
        return out.reshape(*lead, STATE_DIM)

    def _constants(self, like: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        key = (like.device, like.dtype)
        if key not in self._cache:
            self._cache[key] = tuple(t.to(device=like.device, dtype=like.dtype)
                                     for t in (self._angular, self._weights, self._high))
        return self._cache[key]
