"""Torch twin of the reach2d plant: the 3-link planar manipulator and MuJoCo's Euler step."""
from __future__ import annotations

import torch
from torch import Tensor

from torch_proxpi.tasks.reach2d.robot import Reach2DRobot

STATE_DIM = 6  # (q1, q2, q3, dq1, dq2, dq3), MuJoCo's (qpos, qvel); q relative joint angles
ACTION_DIM = 3  # normalised joint torques in [-1, 1]


class Reach2DDynamics:
    """x' = f(x, u): ``substeps`` semi-implicit Euler steps of length ``physics_dt``, torque held.

    In absolute link angles theta = L q (L lower-triangular ones) the kinetic energy has
        D_ii = I_i + m_i r_i^2 + (sum_{k>i} m_k) l_i^2,   D_ij = k_ij cos(theta_j - theta_i),
        k_ij = l_i (m_j r_j + sum_{k>j} m_k l_j)   (i < j),
    and the velocity-product force is b_i = -sum_j k_ij sin(theta_j - theta_i) dtheta_j^2, so in joint
    coordinates M = L^T D L + diag(armature) and c = L^T b. MuJoCo's Euler step treats the joint
    damping implicitly: qacc = (M + h diag(d))^-1 (gear u - d dq - c), then dq += h qacc, q += h dq.
    """

    def __init__(self, robot: Reach2DRobot, physics_dt: float, substeps: int):
        self.robot = robot
        self.physics_dt = physics_dt
        self.substeps = substeps
        l, m = robot.link_lengths, robot.link_masses
        r = [li / 2 for li in l]
        outboard = [sum(m[i + 1:]) for i in range(3)]
        d = [robot.link_inertias[i] + m[i] * r[i] ** 2 + outboard[i] * l[i] ** 2 for i in range(3)]
        k12 = l[0] * (m[1] * r[1] + outboard[1] * l[1])
        k13 = l[0] * m[2] * r[2]
        k23 = l[1] * m[2] * r[2]
        self._k = torch.tensor([k12, k13, k23], dtype=torch.float64)  # pairs (1,2), (1,3), (2,3)
        h = physics_dt
        # Upper triangle (M11, M12, M13, M22, M23, M33) of L^T D L + diag(armature): a constant plus a
        # linear map of x = (x12, x13, x23), x_ij = k_ij cos(theta_j - theta_i).
        a = robot.armature
        self._mass_const = torch.tensor([d[0] + d[1] + d[2] + a[0], d[1] + d[2], d[2],
                                         d[1] + d[2] + a[1], d[2], d[2] + a[2]], dtype=torch.float64)
        self._mass_map = torch.tensor([[2, 1, 0, 0, 0, 0],
                                       [2, 1, 1, 0, 0, 0],
                                       [2, 2, 1, 2, 1, 0]], dtype=torch.float64)
        damping_upper = torch.tensor([robot.damping[0], 0, 0, robot.damping[1], 0, robot.damping[2]],
                                     dtype=torch.float64)
        self._step_mass_const = self._mass_const + h * damping_upper  # the implicit damping of Euler
        lower_ones = torch.tril(torch.ones(3, 3, dtype=torch.float64))  # L: theta = L q
        self._mass_map = self._k[:, None] * self._mass_map
        self._cumulative = lower_ones  # absolute angular velocities L dq
        # theta_j - theta_i for the pairs (1,2), (1,3), (2,3) is (q2, q2 + q3, q3)
        self._relative = torch.tensor([[0, 1, 0], [0, 1, 1], [0, 0, 1]], dtype=torch.float64)
        self._damping = torch.tensor(robot.damping, dtype=torch.float64)
        self._gear = torch.tensor(robot.torque_limits, dtype=torch.float64)
        self._cache: dict[tuple, dict[str, Tensor]] = {}

    def mass_matrix(self, q: Tensor) -> Tensor:
        """M(q) + diag(armature), MuJoCo's joint-space inertia: q [N, 3] -> [N, 3, 3]."""
        c = self._constants(q)
        upper = torch.addmm(c["mass_const"], c["mass_map"], torch.cos(c["relative"] @ q.T))  # [6, N]
        return upper.T[:, _SYMMETRIC_INDEX.to(q.device)]

    def bias_force(self, q: Tensor, dq: Tensor) -> Tensor:
        """Coriolis and centrifugal generalised force c(q, dq) (MuJoCo's qfrc_bias): [N, 3] each -> [N, 3]."""
        c = self._constants(q)
        return self._bias(torch.sin(c["relative"] @ q.T), dq.T, c).T

    def step(self, state: Tensor, action: Tensor) -> Tensor:
        c = self._constants(state)
        lead = state.shape[:-1]
        # Feature-major [3, N] rows keep every op on long contiguous rows (cheap on a CPU).
        x = state.reshape(-1, STATE_DIM).T.contiguous()
        q, dq = x[:3], x[3:]
        tau = c["gear"] * action.reshape(-1, ACTION_DIM).T.clamp(-1.0, 1.0)  # MuJoCo clamps ctrl to ctrlrange
        h = self.physics_dt
        for _ in range(self.substeps):
            relative = c["relative"] @ q
            mass = torch.addmm(c["step_mass_const"], c["mass_map"], torch.cos(relative))
            force = torch.addcmul(tau - self._bias(torch.sin(relative), dq, c), c["damping"], dq, value=-1.0)
            dq = torch.add(dq, _solve_symmetric3(mass, force), alpha=h)
            q = torch.add(q, dq, alpha=h)
        return torch.cat((q, dq)).T.reshape(*lead, STATE_DIM)

    @staticmethod
    def _bias(sin_relative: Tensor, dq: Tensor, c: dict[str, Tensor]) -> Tensor:
        """c = L^T b with b1 = -(y12 w2^2 + y13 w3^2), b2 = y12 w1^2 - y23 w3^2, b3 = y13 w1^2 + y23 w2^2."""
        y12, y13, y23 = (c["k"] * sin_relative).unbind(0)
        w = c["cumulative"] @ dq
        w1, w2, w3 = (w * w).unbind(0)
        b1 = -torch.addcmul(y12 * w2, y13, w3)
        b2 = torch.addcmul(y12 * w1, y23, w3, value=-1.0)
        b3 = torch.addcmul(y13 * w1, y23, w2)
        c2 = b2 + b3
        return torch.stack((b1 + c2, c2, b3))

    def _constants(self, like: Tensor) -> dict[str, Tensor]:
        key = (like.device, like.dtype)
        if key not in self._cache:
            # Column vectors broadcast over the rows of the feature-major layout.
            host = {"mass_const": self._mass_const[:, None], "step_mass_const": self._step_mass_const[:, None],
                    "mass_map": self._mass_map.T, "k": self._k[:, None], "relative": self._relative,
                    "cumulative": self._cumulative, "damping": self._damping[:, None], "gear": self._gear[:, None]}
            self._cache[key] = {n: t.to(device=like.device, dtype=like.dtype).contiguous() for n, t in host.items()}
        return self._cache[key]


_SYMMETRIC_INDEX = torch.tensor([[0, 1, 2], [1, 3, 4], [2, 4, 5]])  # upper-triangle entry of (row, col)


def _solve_symmetric3(upper: Tensor, rhs: Tensor) -> Tensor:
    """Solve A x = rhs for a symmetric positive-definite 3x3 A given as upper-triangle rows [6, N].

    Eliminates x3 (Schur complement on the last entry), then solves the 2x2 system by Cramer's rule:
    a few dozen row operations, far cheaper on a CPU than a batched ``linalg.solve`` of 3x3 blocks.
    """
    a, b, c, d, e, f = upper.unbind(0)
    r0, r1, r2 = rhs.unbind(0)
    inv_f = 1.0 / f
    c_f, e_f = c * inv_f, e * inv_f
    a2 = torch.addcmul(a, c, c_f, value=-1.0)
    b2 = torch.addcmul(b, e, c_f, value=-1.0)
    d2 = torch.addcmul(d, e, e_f, value=-1.0)
    s0 = torch.addcmul(r0, c_f, r2, value=-1.0)
    s1 = torch.addcmul(r1, e_f, r2, value=-1.0)
    inv_det = 1.0 / torch.addcmul(a2 * d2, b2, b2, value=-1.0)
    x0 = torch.addcmul(d2 * s0, b2, s1, value=-1.0) * inv_det
    x1 = torch.addcmul(a2 * s1, b2, s0, value=-1.0) * inv_det
    x2 = (r2 - c * x0 - e * x1) * inv_f
    return torch.stack((x0, x1, x2))
