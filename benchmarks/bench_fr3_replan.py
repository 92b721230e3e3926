"""Time one FR3 replan (K=32, T=20, single-instance noise, ProxPI with the flow prior) beside bare
``mujoco.rollout`` on the same rollouts, for several planning timesteps, and how well a coarse
planning model ranks the samples as the plant's 0.002 s physics would.

    python benchmarks/bench_fr3_replan.py [--repeats 50] [--threads 2] [--timesteps 0.002 0.005 0.01 0.02]

Per planning timestep: ms per replan of bare mujoco.rollout, of the planning model (rollout plus
conversions), of the whole replan as the app runs it (under no_grad: prior, sampling, rollout, cost,
weights, shift), the share of the replan spent outside MuJoCo, and replans per second. Then where the
time outside MuJoCo goes: the model's conversions (model - bare), the flow prior's Euler steps, the
task cost on the predictions, and the controller's own sampling, weights and update (an update on
costs already computed). Then the Spearman rank correlation between the sample costs under that
timestep and under 0.002 s, over the same samples (1 = the same ranking).

    --compile: the controller and the cost through torch.compile (controller.compile=true)
"""
from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.app.runner import TaskCost
from torch_proxpi.priors.flow_matching.prior import load_flow_prior
from torch_proxpi.priors.flow_matching.task_config import fr3_task
from timing import median_seconds as _median_seconds


def median_seconds(fn, repeats: int) -> float:
    return _median_seconds(fn, repeats, warmup=3)


def ranks(x: np.ndarray) -> np.ndarray:
    return np.argsort(np.argsort(x, axis=-1), axis=-1).astype(float)


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    ra, rb = ranks(a) - (a.shape[-1] - 1) / 2, ranks(b) - (b.shape[-1] - 1) / 2
    return float(np.mean((ra * rb).sum(-1) / np.sqrt((ra**2).sum(-1) * (rb**2).sum(-1))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--timesteps", type=float, nargs="+", default=[0.002, 0.005, 0.01, 0.02])
    parser.add_argument("--seed", type=int, default=0, help="the OOD problem (its sphere's sensors are on)")
    parser.add_argument("--compile", action="store_true", help="torch.compile the controller's update and the cost")
    args = parser.parse_args()
    torch.set_num_threads(1)  # torch work is small; the threads go to mujoco.rollout
    reference, costs = None, {}
    print(f"FR3 obstacle, OOD seed {args.seed}, K=32, T=20, {args.threads} rollout threads, torch 1 thread, "
          f"mujoco {mujoco.__version__}")
    header = (f"{'planning dt':>11}{'substeps':>9}{'bare ms':>9}{'model ms':>9}{'update ms':>10}{'outside %':>10}"
              f"{'replans/s':>10} | outside MuJoCo, ms: {'convert':>7}{'prior':>7}{'cost':>7}{'sampling+weights':>17}")
    print(header)
    for dt in args.timesteps:
        task, config = fr3_task([f"task.planning.timestep={dt}"])
        d = config["controller_defaults"]
        env = task.make_env([args.seed], ood=True)
        state = env.reset()
        model = task.make_planning_model(env, "mujoco", threads=args.threads)
        prior = load_flow_prior(task, d["T"])
        prior.reset(1, [args.seed])
        cost = TaskCost(task, model, env.scene, compile=args.compile)
        low, high = task.action_bounds()
        ctrl = MPPI(horizon=d["T"], action_dim=7, num_samples=d["K"], sigma=d["sigma"], temperature=d["lam"],
                    scheme=schemes.ProxPI(alpha=d["alpha"]), noise=d["noise"], action_low=low, action_high=high,
                    rollout_cost=cost, compile=args.compile)
        ctrl.reset(1, seeds=[0], nominal=task.initial_nominal(state, d["T"]))
        samples = ctrl.improve(lambda v: cost(state, v), ctrl.nominal, prior(state, env.scene),
                               torch.Generator().manual_seed(1))[1]["samples"]
        physics = np.repeat(state.double().numpy(), d["K"], axis=0)
        controls = np.repeat(samples[0].double().numpy(), model.substeps, axis=1)
        models = [model.models[0]] * d["K"]
        bare = median_seconds(lambda: model._pool.rollout(models, model._datas, physics, controls), args.repeats)
        through_model = median_seconds(lambda: model.rollout(state, samples), args.repeats)

        def replan():
            ctrl.nominal = task.initial_nominal(state, d["T"])
            ctrl(state, prior=prior(state, env.scene))

        with torch.no_grad():  # as the app's runner: no autograd graph on the control path
            update = median_seconds(replan, args.repeats)
            plan = prior(state, env.scene)
            predicted = model.rollout(state, samples)
            scores = cost.cost(state, predicted, samples, env.scene)
            prior_s = median_seconds(lambda: prior(state, env.scene), args.repeats)
            cost_s = median_seconds(lambda: cost.cost(state, predicted, samples, env.scene), args.repeats)
            controller_s = median_seconds(lambda: ctrl.improve(lambda v: scores, ctrl.nominal, plan,
                                                               ctrl.generators), args.repeats)
        outside = 1 - bare / update
        print(f"{dt:>11.3f}{model.substeps:>9d}{1e3 * bare:>9.1f}{1e3 * through_model:>9.1f}{1e3 * update:>10.1f}"
              f"{100 * outside:>10.1f}{1 / update:>10.1f} | {'':>19}{1e3 * (through_model - bare):>7.2f}"
              f"{1e3 * prior_s:>7.2f}{1e3 * cost_s:>7.2f}{1e3 * controller_s:>17.2f}")
        # the same 32 x 8 sample sets scored under every timestep
        if reference is None:
            generator = torch.Generator().manual_seed(2)
            nominal = prior(state, env.scene)
            reference = torch.stack([ctrl.improve(lambda v: cost(state, v), nominal, nominal, generator)[1]["samples"]
                                     for _ in range(8)])
        costs[dt] = torch.stack([cost(state, s) for s in reference]).squeeze(1).numpy()
        model.close()
        env.close()
    finest = min(costs)
    print(f"rank agreement with {finest} s planning physics (Spearman, mean over 8 sample sets of 32):")
    for dt, c in costs.items():
        print(f"  {dt:.3f} s: {spearman(c, costs[finest]):.3f}")


if __name__ == "__main__":
    main()
