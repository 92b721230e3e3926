"""torch_proxpi inside your own training loop: no Hydra, batched environments, GPU if present.

ProxPI controls B nav2d robots at once in the OOD world (a cylinder the SAC prior never saw) and
FineTuneLoop fine-tunes the prior through it: every iteration runs the B episodes as one batch (and,
with --rehearsal, the same seeds in the obstacle-free training world beside them) and takes one Adam
step per replan on the loss of the controller's output. Every iteration the prior alone is scored on
held-out seeds (1000+); the checkpoint and learning_curve.csv go to --out, and a rerun resumes there.

    python examples/learning_loop.py --iterations 3 --robots 16 --loss distill_nominal --rehearsal 0.3
"""
from __future__ import annotations

import argparse
from pathlib import Path

import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.finetune import FineTuneLoop, LoopSettings, World
from torch_proxpi.finetune.losses import LOSSES, make_loss
from torch_proxpi.priors import load_sac_prior
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.prior_only import run_prior_only
from torch_proxpi.tasks.nav2d import Nav2DTask

HORIZON = 20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--robots", type=int, default=16, help="episodes run as one batch")
    parser.add_argument("--steps", type=int, default=None, help="control steps per episode (default: the task's)")
    parser.add_argument("--loss", choices=sorted(LOSSES), default="distill_nominal")
    parser.add_argument("--rehearsal", type=float, default=0.3, help="weight of the ID episodes' loss")
    parser.add_argument("--out", type=Path, default=Path("outputs/learning_loop"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")

    task = Nav2DTask(episode_steps=args.steps) if args.steps else Nav2DTask()
    prior = load_sac_prior(task, horizon=HORIZON).to(device)  # an nn.Module: U_p [B, T, nu] from the state
    low, high = task.action_bounds()

    def world(seeds, ood):  # B plants of one world, a controller for them, its sample cost (no gradient needed)
        env = task.make_env(seeds, ood=ood)
        model = task.make_planning_model(env, "torch")  # the exact torch twin (or "mujoco": constants either way)
        controller = MPPI(horizon=HORIZON, action_dim=task.action_dim, num_samples=64, sigma=0.15, temperature=0.1,
                          scheme=schemes.ProxPI(alpha=2.0), action_low=low, action_high=high).to(device)
        return World(env, controller, lambda state, V, scene: task.cost(state, model.rollout(state, V), V, scene),
                     close=lambda: (model.close(), env.close()))

    held_out = [1000 + s for s in range(args.robots)]
    alone = ClosedLoopPolicyPrior(prior.policy, prior.dynamics, prior.observation, 1)  # the prior's first step only

    def evaluate(_prior):  # progress of the prior alone (no MPPI) on held-out placements, in both worlds
        alone.cpu()
        scores = {f"prior_alone_{'ood' if ood else 'id'}": float(run_prior_only(task, alone, held_out, ood).progress.mean())
                  for ood in (False, True)}
        prior.to(device)
        return scores

    settings = LoopSettings(iterations=args.iterations, seeds=tuple(range(args.robots)), steps=task.episode_steps,
                            rehearsal=args.rehearsal)
    loop = FineTuneLoop(task, prior, make_loss(args.loss, task), torch.optim.Adam(prior.parameters(), lr=3e-3),
                        world, settings, evaluate, args.out, provenance={"example": "learning_loop.py"})
    for row in loop.run():
        loss = f"loss {row['loss']:.4f}, " if "loss" in row else ""
        print(f"iteration {row['iteration']}: {loss}held-out prior alone ID {row['prior_alone_id']:.3f}, "
              f"OOD {row['prior_alone_ood']:.3f}")
    print(f"learning curve: {args.out / 'learning_curve.csv'} ({device})")


if __name__ == "__main__":
    main()
