"""torch_proxpi inside your own training loop: no Hydra, batched environments, GPU if present.

ProxPI controls B nav2d robots at once (the OOD world: a cylinder the SAC prior never saw) and the prior
is fine-tuned online through the controller: the loss is the task cost of ProxPI's improved plan on the
differentiable twin, and its gradient reaches the prior's weights through ProxPI's sample weights only
(the sample costs are constants, so they could as well come from MuJoCo). Afterwards the tuned prior
controls the same robots under torch.no_grad(), where nothing is recorded.

    python examples/learning_loop.py --episodes 2 --robots 16
"""
from __future__ import annotations

import argparse

import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.finetune import NominalTaskCost, PriorFineTuner, ThroughController
from torch_proxpi.priors import load_sac_prior
from torch_proxpi.tasks.nav2d import Nav2DTask


def run_episode(task, controller, prior, optimizer, seeds, steps, device):
    """One batch of episodes, one replan (and, with autograd on, one prior update) per control step."""
    env = task.make_env(seeds)  # B MuJoCo plants stepped together, one per seed
    model = task.make_planning_model(env, "torch")  # the exact torch twin: any device, differentiable

    def sample_cost(state, samples):  # (state [B, nx], V [B, K, T, nu]) -> S [B, K]
        return task.cost(state, model.rollout(state, samples), samples, env.scene.to(device))

    tuner = PriorFineTuner(ThroughController(controller, prior, sample_cost), NominalTaskCost(task), optimizer)
    tuner.stepper.reset(len(seeds), seeds)  # the controller's zero nominal and per-seed noise
    state, losses = env.reset().to(device), []
    for _ in range(steps):
        step = tuner.step(state, env.scene.to(device))
        losses.append(step.loss)
        state = env.step(step.action.cpu()).to(device)
    progress = task.progress(env.trace(), env.scene)
    env.close()
    return float(progress.mean()), int(env.collided().sum()), sum(losses) / len(losses)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--robots", type=int, default=16, help="episodes run as one batch")
    parser.add_argument("--steps", type=int, default=None, help="control steps per episode (default: the task's)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")

    task = Nav2DTask(ood=True)
    steps = args.steps or task.episode_steps
    horizon = 20
    prior = load_sac_prior(task, horizon=horizon).to(device)  # an nn.Module: U_p [B, T, nu] from the state
    low, high = task.action_bounds()
    controller = MPPI(horizon=horizon, action_dim=task.action_dim, num_samples=64, sigma=0.15, temperature=0.1,
                      scheme=schemes.ProxPI(alpha=2.0), action_low=low, action_high=high).to(device)
    optimizer = torch.optim.Adam(prior.parameters(), lr=1e-3)

    seeds = list(range(args.robots))
    for episode in range(args.episodes):
        progress, collisions, loss = run_episode(task, controller, prior, optimizer, seeds, steps, device)
        print(f"episode {episode}: ProxPI progress {progress:.3f}, {collisions} collisions, mean loss {loss:.3f}")
    with torch.no_grad():  # control only: no graph, no update
        progress, collisions, _ = run_episode(task, controller, prior, optimizer, [1000 + s for s in seeds], steps,
                                             device)
    print(f"held-out seeds, tuned prior, no_grad: ProxPI progress {progress:.3f}, {collisions} collisions ({device})")


if __name__ == "__main__":
    main()
