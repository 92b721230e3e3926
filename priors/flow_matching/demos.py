"""Obstacle-free IK reaching demonstrations for the FR3 flow prior, executed in MuJoCo.

    python -m torch_proxpi.priors.flow_matching.demos --demos 1500 --out outputs/fr3_demos.pt

Each demonstration is an ID problem of the task's own sampler (random start, 6-DoF target in the
reachable workspace, IK goal configuration nearest the start), on seeds far from the evaluation
seeds. The direct reach (minimum-jerk joint motion to the goal configuration) is executed on the
plant, so the recorded joint states are those the position actuators really produce.

File layout (torch.save, loads with weights_only=True), N demos of L control steps:
    q, dq       [N, L, 7]  joint state before each step
    targets     [N, L, 7]  joint-position target applied at each step (the goal held after the reach)
    goal_position [N, 3], goal_quat [N, 4] (w, x, y, z)
    length      [N] long   steps that count: the reach plus the hold
    task_config the task config the problems were drawn from
    seeds       [N] long
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from torch_proxpi.priors.flow_matching.task_config import load_task_config
from torch_proxpi.tasks.fr3.kinematics import fr3_chain
from torch_proxpi.tasks.fr3.plant import FR3Plant
from torch_proxpi.tasks.fr3.reach import ReachProfile
from torch_proxpi.tasks.fr3.scenario import FR3Scenario, ProblemSampler
from torch_proxpi.tasks.fr3.scene import compile_scene
from torch_proxpi.tasks.params import build_params

FIRST_DEMO_SEED = 1_000_000  # evaluation uses 0-49 and 1000+
HOLD_S = 1.0  # [s] demonstrated holding at the goal after the reach


def generate(demos: int, task_config: dict, batch: int = 100, first_seed: int = FIRST_DEMO_SEED,
             log=print) -> dict[str, torch.Tensor]:
    scenario = build_params(FR3Scenario, task_config["scenario"], "fr3.scenario")
    profile = build_params(ReachProfile, task_config["reach"], "fr3.reach")
    dt = task_config["control_dt"]
    sampler = ProblemSampler(scenario, fr3_chain(torch.float64), dt, profile)
    steps = int(np.ceil((profile.max_duration + HOLD_S) / dt))
    model = compile_scene(None)  # free space: one model serves every demonstration
    out = {k: [] for k in ("q", "dq", "targets", "goal_position", "goal_quat", "length", "seeds")}
    dropped = 0
    start = time.perf_counter()
    for first in range(first_seed, first_seed + demos, batch):
        seeds = list(range(first, min(first + batch, first_seed + demos)))
        problems = [sampler.sample(s, ood=False) for s in seeds]
        plans = np.zeros((len(seeds), steps, 7))
        lengths = np.zeros(len(seeds), dtype=np.int64)
        for i, p in enumerate(problems):
            route, duration = sampler.direct_reach(p.start, p.goal_configuration)
            plans[i, :len(route)] = route
            plans[i, len(route):] = p.goal_configuration
            lengths[i] = min(steps, len(route) + int(round(HOLD_S / dt)))
        plant = FR3Plant([model] * len(seeds), np.stack([p.start for p in problems]),
                         np.stack([p.goal_position for p in problems]), np.stack([p.goal_quat for p in problems]), dt)
        plant.reset()
        q, dq = np.zeros((len(seeds), steps, 7)), np.zeros((len(seeds), steps, 7))
        for t in range(steps):
            q[:, t], dq[:, t] = plant.joint_state()
            plant.step(plans[:, t])
        keep = ~plant.collided  # the route is checked every 5 steps; tracking lag may still touch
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
    parser.add_argument("--demos", type=int, default=1500)
    parser.add_argument("--out", type=Path, default=Path("outputs/fr3_demos.pt"))
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    task_config = load_task_config()
    start = time.perf_counter()
    data = generate(args.demos, task_config)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save({**data, "task_config": task_config, "wall_s": time.perf_counter() - start}, args.out)
    print(f"wrote {args.out}: {len(data['length'])} demos, {int(data['length'].sum())} steps, "
          f"{args.out.stat().st_size / 1e6:.1f} MB, {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
