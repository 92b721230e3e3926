"""The flow prior alone in MuJoCo: each control step, query a plan and execute its first target.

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

from torch_proxpi.priors.flow_matching.checkpoint import DEFAULT_CHECKPOINT, load_flow
from torch_proxpi.priors.flow_matching.model import PlanFlow, condition_features
from torch_proxpi.priors.flow_matching.task_config import load_task_config
from torch_proxpi.tasks.fr3.kinematics import fr3_chain
from torch_proxpi.tasks.fr3.plant import FR3Plant
from torch_proxpi.tasks.fr3.progress import fr3_progress
from torch_proxpi.tasks.fr3.reach import ReachProfile
from torch_proxpi.tasks.fr3.scenario import FR3Scenario, ProblemSampler
from torch_proxpi.tasks.fr3.scene import scene_models
from torch_proxpi.tasks.params import build_params


def prior_alone(flow: PlanFlow, task_config: dict, seeds: list[int], ood: bool) -> dict:
    scenario = build_params(FR3Scenario, task_config["scenario"], "fr3.scenario")
    profile = build_params(ReachProfile, task_config["reach"], "fr3.reach")
    dt, steps = task_config["control_dt"], task_config["episode_steps"]
    problems = [ProblemSampler(scenario, fr3_chain(torch.float64), dt, profile).sample(s, ood) for s in seeds]
    goal_position = np.stack([p.goal_position for p in problems])
    goal_quat = np.stack([p.goal_quat for p in problems])
    plant = FR3Plant(scene_models([p.obstacle for p in problems]), np.stack([p.start for p in problems]),
                     goal_position, goal_quat, dt)
    plant.reset()
    generators = [torch.Generator().manual_seed(s) for s in seeds]
    goal_position_t, goal_quat_t = torch.as_tensor(goal_position).float(), torch.as_tensor(goal_quat).float()
    positions, quats = [], []
    for _ in range(steps):
        p, qt = plant.end_effector()
        positions.append(p), quats.append(qt)
        q, dq = (torch.as_tensor(a).float() for a in plant.joint_state())
        noise = torch.stack([torch.randn(flow.horizon * flow.action_dim, generator=g) for g in generators])
        with torch.no_grad():
            plan = flow.sample(condition_features(q, dq, goal_position_t, goal_quat_t), q, noise)
        plant.step(plan[:, 0].double().numpy())
    p, qt = plant.end_effector()
    positions.append(p), quats.append(qt)
    collided = torch.from_numpy(plant.collided.copy())
    progress = fr3_progress(torch.as_tensor(np.stack(positions, 1)), torch.as_tensor(np.stack(quats, 1)),
                            torch.as_tensor(goal_position), torch.as_tensor(goal_quat), collided)
    return {"progress": progress.tolist(), "collided": collided.tolist()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", type=Path, default=DEFAULT_CHECKPOINT)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--ood", action="store_true")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    task_config = load_task_config()
    flow, _ = load_flow(args.checkpoint, task_config)
    start = time.perf_counter()
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    result = prior_alone(flow.eval(), task_config, seeds, args.ood)
    progress = np.array(result["progress"])
    print(f"{'OOD' if args.ood else 'ID'} seeds {seeds[0]}-{seeds[-1]}: progress {progress.mean():.3f} "
          f"+- {progress.std():.3f}, collisions {sum(result['collided'])}/{len(seeds)}, "
          f"{time.perf_counter() - start:.0f} s")
    print("per seed:", " ".join(f"{p:.2f}" for p in progress))


if __name__ == "__main__":
    main()
