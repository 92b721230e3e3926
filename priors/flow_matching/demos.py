"""Obstacle-free IK reaching demonstrations for the FR3 flow prior, executed on the task's plant.

    python -m torch_proxpi.priors.flow_matching.demos --demos 1100 --out outputs/fr3_demos.pt

Each demo depends only on its own seed, so processes on disjoint ranges (``--first-seed``, a multiple
of 100 past the first) produce exactly the demos of one run, and ``train --data a.pt b.pt`` joins them.

Each demonstration is an ID problem of the task's own sampler (random start, 6-DoF target in the
reachable workspace, IK goal configuration nearest the start), on seeds far from the evaluation
seeds. The direct reach (critically damped joint motion to the goal configuration) is executed on the
MuJoCo plant, so the recorded joint states are those the position actuators really produce.

The executed targets carry a smooth random perturbation (an Ornstein-Uhlenbeck process, its scale
drawn per demo up to ``--perturbation``) while the recorded targets stay the clean plan: the states
then spread around the reach and the labels say how to get back onto it (DART, Laskey et al. 2017).
Without it the prior, executing the first target of each plan, drifted off the demonstrated states
within a second and never recovered (prior-alone ID progress 0.36 over seeds 0-9).

File layout (torch.save, loads with weights_only=True), N demos of L control steps:
    q, dq         [N, L, 7]  joint state before each step
    targets       [N, L, 7]  the clean plan's joint-position targets at each step (the goal held after the reach)
    goal_position [N, 3], goal_quat [N, 4] (w, x, y, z)
    length        [N] long   steps that count: the reach plus HOLD_S of holding
    seeds         [N] long
    task_parameters, task_config: what the problems were drawn from
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from torch_proxpi.priors.flow_matching.task_config import fr3_task
from torch_proxpi.tasks.fr3.task import FR3ObstacleTask

FIRST_DEMO_SEED = 1_000_000  # evaluation uses 0-49 and 1000+
HOLD_S = 1.0  # [s] demonstrated holding at the goal after the reach
PERTURBATION_SEED_OFFSET = 7_000_001


def perturbation(seed: int, steps: int, largest: float, correlation_s: float, dt: float) -> np.ndarray:
    """[steps, 7] Ornstein-Uhlenbeck joint-target perturbation, stationary std uniform in [0, largest] [rad]."""
    rng = np.random.default_rng(PERTURBATION_SEED_OFFSET + seed)
    scale = rng.uniform(0.0, largest)
    a = np.exp(-dt / correlation_s)
    out = np.zeros((steps, 7))
    x = scale * rng.standard_normal(7)
    for t in range(steps):
        out[t] = x
        x = a * x + scale * np.sqrt(1 - a * a) * rng.standard_normal(7)
    return out


def generate(task: FR3ObstacleTask, demos: int, largest_perturbation: float, correlation_s: float,
             batch: int = 100, first_seed: int = FIRST_DEMO_SEED, log=print) -> dict[str, torch.Tensor]:
    dt, sampler = task.control_dt, task.sampler
    steps = int(np.ceil((task.reach.duration + HOLD_S) / dt))
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("q", "dq", "targets", "goal_position", "goal_quat",
                                                        "length", "seeds")}
    dropped = 0
    start = time.perf_counter()
    for first in range(first_seed, first_seed + demos, batch):
        seeds = list(range(first, min(first + batch, first_seed + demos)))
        problems = [task.problem(s, ood=False) for s in seeds]
        plans = np.zeros((len(seeds), steps, 7))
        lengths = np.zeros(len(seeds), dtype=np.int64)
        for i, p in enumerate(problems):
            route = sampler.direct_reach(p.start, p.goal_configuration)
            plans[i, :len(route)] = route
            plans[i, len(route):] = p.goal_configuration
            lengths[i] = min(steps, len(route) + int(round(HOLD_S / dt)))
        executed = plans + np.stack([perturbation(s, steps, largest_perturbation, correlation_s, dt) for s in seeds])
        env = task.make_env(seeds, ood=False)
        state = env.reset()
        q, dq = np.zeros((len(seeds), steps, 7)), np.zeros((len(seeds), steps, 7))
        for t in range(steps):
            q[:, t], dq[:, t] = task.layout.qpos(state).numpy(), task.layout.qvel(state).numpy()
            state = env.step(torch.from_numpy(executed[:, t]))
        # the sampler checks the route every 5 steps; tracking lag may still touch the floor or the arm itself
        keep = np.array([not any(sampler.probe.in_contact(qt) for qt in q[i]) for i in range(len(seeds))])
        dropped += int((~keep).sum())
        for key, value in (("q", q), ("dq", dq), ("targets", plans), ("length", lengths), ("seeds", np.array(seeds)),
                           ("goal_position", np.stack([p.goal_position for p in problems])),
                           ("goal_quat", np.stack([p.goal_quat for p in problems]))):
            out[key].append(value[keep])
        log(f"{first + len(seeds) - first_seed}/{demos} demos, {dropped} dropped for contact, "
            f"{time.perf_counter() - start:.0f} s")
    data = {k: torch.from_numpy(np.concatenate(v)) for k, v in out.items()}
    for k in ("q", "dq", "targets", "goal_position", "goal_quat"):
        data[k] = data[k].float()
    return data


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demos", type=int, default=1100)
    parser.add_argument("--out", type=Path, default=Path("outputs/fr3_demos.pt"))
    parser.add_argument("--first-seed", type=int, default=FIRST_DEMO_SEED,
                        help="demos use seeds from here on (run several processes on disjoint ranges)")
    parser.add_argument("--perturbation", type=float, default=0.05, help="[rad] largest perturbation std")
    parser.add_argument("--correlation", type=float, default=0.2, help="[s] perturbation correlation time")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    start = time.perf_counter()
    task, task_config = fr3_task()
    data = generate(task, args.demos, args.perturbation, args.correlation, first_seed=args.first_seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save({**data, "task_parameters": task.prior_parameters(), "task_config": task_config,
                "perturbation": args.perturbation, "correlation_s": args.correlation,
                "wall_s": time.perf_counter() - start}, args.out)
    print(f"wrote {args.out}: {len(data['length'])} demos, {int(data['length'].sum())} steps, "
          f"{args.out.stat().st_size / 1e6:.1f} MB, {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
