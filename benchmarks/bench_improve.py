"""Time one MPPI update on a cheap torch dynamics, beside pytorch_mppi on the same problem.

2D holonomic point robot, state (x, y, yaw), action (v_x, v_y, omega) in the body frame,
K=64, T=20, nu=3. Prints milliseconds per update and per problem-update.

    python benchmarks/bench_improve.py [--repeats 200] [--threads 2] [--noise spline]
"""
from __future__ import annotations

import argparse
import time

import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.noise import NOISE_KINDS

K, T, NU, DT = 64, 20, 3, 0.1
GOAL = torch.tensor([2.0, 1.0])


def step(state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
    """Body-frame velocities integrated for one period: [..., 3] x [..., 3] -> [..., 3]."""
    yaw = state[..., 2]
    c, s = torch.cos(yaw), torch.sin(yaw)
    vx, vy, omega = action[..., 0], action[..., 1], action[..., 2]
    return torch.stack([state[..., 0] + DT * (c * vx - s * vy),
                        state[..., 1] + DT * (s * vx + c * vy),
                        yaw + DT * omega], dim=-1)


def running_cost(state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
    return (state[..., :2] - GOAL).square().sum(-1) + 0.01 * action.square().sum(-1)


def rollout_cost(state: torch.Tensor, V: torch.Tensor) -> torch.Tensor:
    """state [B, 3], V [B, K, T, 3] -> S [B, K], summing the same running cost as pytorch_mppi."""
    x = state[:, None, :].expand(-1, V.shape[1], -1)
    total = torch.zeros(V.shape[:2], dtype=V.dtype)
    for action in V.unbind(dim=2):
        x = step(x, action)
        total = total + running_cost(x, action)
    return total


def seconds_per_call(fn, repeats: int) -> float:
    for _ in range(max(3, repeats // 10)):
        fn()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - start) / repeats


def time_torch_proxpi(batch: int, compiled: bool, repeats: int, noise: str) -> float:
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.15, temperature=0.1,
                scheme=schemes.ProxPI(alpha=2.0), action_low=-1.0, action_high=1.0, noise=noise)
    state = torch.zeros(batch, 3)
    nominal = torch.zeros(batch, T, NU)
    prior = torch.full((batch, T, NU), 0.3)
    generator = torch.Generator().manual_seed(0)
    cost = torch.compile(lambda V: rollout_cost(state, V)) if compiled else (lambda V: rollout_cost(state, V))
    return seconds_per_call(lambda: ctrl.improve(cost, nominal, prior=prior, generator=generator), repeats)


def time_pytorch_mppi(repeats: int) -> float:
    from pytorch_mppi import MPPI as ReferenceMPPI

    ctrl = ReferenceMPPI(step, running_cost, nx=3, noise_sigma=0.15**2 * torch.eye(NU), num_samples=K,
                         horizon=T, lambda_=0.1, u_min=-torch.ones(NU), u_max=torch.ones(NU))
    state = torch.zeros(3)
    return seconds_per_call(lambda: ctrl.command(state), repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--threads", type=int, default=torch.get_num_threads())
    parser.add_argument("--noise", choices=NOISE_KINDS, default="gaussian", help="torch_proxpi's sampling noise")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    reference = time_pytorch_mppi(args.repeats)
    print(f"K={K} T={T} nu={NU}, torch {torch.__version__}, {args.threads} threads, noise={args.noise}")
    print(f"{'controller':<34}{'ms/update':>12}{'ms/problem':>12}{'vs ref B=1':>12}")
    print(f"{'pytorch_mppi.MPPI.command B=1':<34}{1e3 * reference:>12.3f}{1e3 * reference:>12.3f}{1.0:>12.1f}")
    for compiled in (False, True):
        for batch in (1, 50):
            seconds = time_torch_proxpi(batch, compiled, args.repeats, args.noise)
            name = f"torch_proxpi ProxPI {'compiled' if compiled else 'eager'} B={batch}"
            per_problem = seconds / batch
            print(f"{name:<34}{1e3 * seconds:>12.3f}{1e3 * per_problem:>12.3f}{reference / per_problem:>12.1f}")


if __name__ == "__main__":
    main()
