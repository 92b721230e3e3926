"""Time one MPPI update on a cheap torch dynamics, beside pytorch_mppi on the same problem, in one process.

2D holonomic point robot, state (x, y, yaw), action (v_x, v_y, omega) in the body frame,
K=64, T=20, nu=3. Prints milliseconds per update and per problem-update, for B=1 and B=50 problems
in one batch, eager and compiled (MPPI(compile=True) and the cost through torch.compile), beside
pytorch_mppi 0.9.1 (one problem per controller: B=50 is 50 calls) eager and with its dynamics and
running cost through torch.compile. Both sides score the same running cost of the same dynamics.

    python benchmarks/bench_improve.py [--repeats 200] [--threads 1] [--noise spline] [--cost loop|vectorised]

--cost loop (default) steps the dynamics T times, as pytorch_mppi does; vectorised computes the same
states with cumulative sums over the horizon (torch_proxpi's cost sees whole sequences, pytorch_mppi's
a step at a time). Compilation time (the first update) is printed apart; the timed updates follow it.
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


def vectorised_rollout_cost(state: torch.Tensor, V: torch.Tensor) -> torch.Tensor:
    """rollout_cost without the loop: the yaw is a cumulative sum, then so are the positions."""
    omega = V[..., 2]
    yaw_after = state[:, None, None, 2] + DT * omega.cumsum(dim=-1)
    yaw_before = yaw_after - DT * omega
    c, s = torch.cos(yaw_before), torch.sin(yaw_before)
    vx, vy = V[..., 0], V[..., 1]
    x = state[:, None, None, 0] + DT * (c * vx - s * vy).cumsum(dim=-1)
    y = state[:, None, None, 1] + DT * (s * vx + c * vy).cumsum(dim=-1)
    return ((x - GOAL[0]).square() + (y - GOAL[1]).square() + 0.01 * V.square().sum(-1)).sum(-1)


COSTS = {"loop": rollout_cost, "vectorised": vectorised_rollout_cost}


def first_call_seconds(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def interleaved_seconds(updates: dict[str, object], repeats: int, rounds: int = 7) -> dict[str, float]:
    """Median seconds per call of each update, timed round-robin (a block of calls of each per round), so
    that a shared machine's changing load falls on every row alike."""
    for fn in updates.values():
        for _ in range(3):
            fn()
    block = max(1, repeats // rounds)
    times: dict[str, list[float]] = {name: [] for name in updates}
    for _ in range(rounds):
        for name, fn in updates.items():
            start = time.perf_counter()
            for _ in range(block):
                fn()
            times[name].append((time.perf_counter() - start) / block)
    return {name: sorted(t)[len(t) // 2] for name, t in times.items()}


def torch_proxpi_update(batch: int, compiled: bool, noise: str, cost_name: str):
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.15, temperature=0.1,
                scheme=schemes.ProxPI(alpha=2.0), action_low=-1.0, action_high=1.0, noise=noise, compile=compiled)
    state = torch.zeros(batch, 3)
    nominal = torch.zeros(batch, T, NU)
    prior = torch.full((batch, T, NU), 0.3)
    generator = torch.Generator().manual_seed(0)
    scored = torch.compile(COSTS[cost_name]) if compiled else COSTS[cost_name]
    return lambda: ctrl.improve(lambda V: scored(state, V), nominal, prior=prior, generator=generator)


def pytorch_mppi_update(compiled: bool):
    from pytorch_mppi import MPPI as ReferenceMPPI

    dynamics, cost = (torch.compile(step), torch.compile(running_cost)) if compiled else (step, running_cost)
    ctrl = ReferenceMPPI(dynamics, cost, nx=3, noise_sigma=0.15**2 * torch.eye(NU), num_samples=K,
                         horizon=T, lambda_=0.1, u_min=-torch.ones(NU), u_max=torch.ones(NU))
    state = torch.zeros(3)
    return lambda: ctrl.command(state)


def check_costs_agree() -> None:
    V = 0.5 * torch.randn(3, K, T, NU, generator=torch.Generator().manual_seed(0))
    state = torch.randn(3, 3, generator=torch.Generator().manual_seed(1))
    loop, vectorised = rollout_cost(state, V), vectorised_rollout_cost(state, V)
    if not torch.allclose(loop, vectorised, rtol=1e-4, atol=1e-3):
        raise AssertionError(f"the two rollout costs disagree by {(loop - vectorised).abs().max():.3g}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--noise", choices=NOISE_KINDS, default="gaussian", help="torch_proxpi's sampling noise")
    parser.add_argument("--cost", choices=tuple(COSTS), default="loop", help="torch_proxpi's rollout of the cost")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    check_costs_agree()

    print(f"K={K} T={T} nu={NU}, torch {torch.__version__}, {args.threads} threads, noise={args.noise}, "
          f"torch_proxpi cost={args.cost}")
    rows = {}  # name -> (update, problems per update)
    for compiled in (False, True):
        rows[f"pytorch_mppi.MPPI.command {'compiled' if compiled else 'eager'} B=1"] = (pytorch_mppi_update(compiled), 1)
    for compiled in (False, True):
        for batch in (1, 50):
            rows[f"torch_proxpi ProxPI {'compiled' if compiled else 'eager'} B={batch}"] = (
                torch_proxpi_update(batch, compiled, args.noise, args.cost), batch)
    first = {name: first_call_seconds(update) for name, (update, _) in rows.items()}
    seconds = interleaved_seconds({name: update for name, (update, _) in rows.items()}, args.repeats)
    reference = seconds["pytorch_mppi.MPPI.command eager B=1"]
    print(f"{'controller':<44}{'ms/update':>11}{'ms/problem':>11}{'vs ref B=1':>11}{'first s':>9}")
    for name, (_, batch) in rows.items():
        per_problem = seconds[name] / batch
        print(f"{name:<44}{1e3 * seconds[name]:>11.3f}{1e3 * per_problem:>11.3f}{reference / per_problem:>11.1f}"
              f"{first[name]:>9.1f}")
    print("vs ref: pytorch_mppi eager's ms per problem over this row's; first s: the first update (compilation);"
          " rows timed round-robin, medians of 7 rounds")


if __name__ == "__main__":
    main()
