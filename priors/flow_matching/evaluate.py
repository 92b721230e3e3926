"""The flow prior alone on the FR3 plant: each control step, query a plan and execute its first target.

    python -m torch_proxpi.priors.flow_matching.evaluate --seeds 50 [--first-seed 1000] [--ood]

Prints eq. 25 progress (mean, per seed) and collisions. In free space the prior should reach its
commanded poses (progress near 1); with the OOD sphere across the direct reach it should collide.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from torch_proxpi.priors.flow_matching.checkpoint import DEFAULT_CHECKPOINT
from torch_proxpi.priors.flow_matching.prior import FlowPrior, load_flow_prior
from torch_proxpi.priors.flow_matching.task_config import fr3_task
from torch_proxpi.tasks.fr3.task import FR3ObstacleTask


def prior_alone(task: FR3ObstacleTask, prior: FlowPrior, seeds: list[int], ood: bool) -> dict:
    env = task.make_env(seeds, ood)
    state = env.reset()
    prior.reset(len(seeds), seeds)
    with torch.no_grad():
        for _ in range(task.episode_steps):
            state = env.step(prior(state, env.scene)[:, 0])
    trace = env.trace()
    return {"progress": task.progress(trace, env.scene).tolist(), "collided": trace.collided.tolist(),
            "collision_step": trace.collision_step.tolist()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", type=Path, default=DEFAULT_CHECKPOINT)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--ood", action="store_true")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    task, _ = fr3_task()
    prior = load_flow_prior(task, task.controller_defaults["T"], str(args.checkpoint))
    start = time.perf_counter()
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    result = prior_alone(task, prior, seeds, args.ood)
    progress = np.array(result["progress"])
    print(f"{'OOD' if args.ood else 'ID'} seeds {seeds[0]}-{seeds[-1]}: progress {progress.mean():.3f} "
          f"+- {progress.std():.3f}, collisions {sum(result['collided'])}/{len(seeds)}, "
          f"{time.perf_counter() - start:.0f} s")
    print("per seed:", " ".join(f"{p:.2f}" for p in progress))


if __name__ == "__main__":
    main()
