"""Time one FR3 replan (K=32, T=20, single-instance noise, ProxPI with the flow prior) beside bare
``mujoco.rollout`` on the same rollouts, for several planning timesteps, and how well a coarse
planning model ranks the samples as the plant's 0.002 s physics would.

    python benchmarks/bench_fr3_replan.py [--repeats 50] [--threads 2] [--timesteps 0.002 0.005 0.01 0.02]

Per planning timestep: ms per replan of bare mujoco.rollout (the very call the planning model makes), of
the planning model (rollout plus conversions), and of the whole replan as the app runs it (under no_grad:
prior, sampling, rollout, cost, weights, shift), twice: with the prior queried first ("prior first") and
with it queried in a worker thread beside the sample rollout ("beside", what the app does for ProxPI);
the share of each spent outside MuJoCo, and replans per second. Then where the time outside MuJoCo
goes: the model's conversions (model - bare), the flow prior's Euler steps, the task cost on the
predictions, and the controller's own sampling, weights and update (an update on costs already
computed). All of one timestep's timings are taken in turn, one call of each per round, so that a
shared machine's load falls on them alike; the load average is printed with them. Then the Spearman
rank correlation between the sample costs under that timestep and under 0.002 s, over the same samples
(1 = the same ranking).

    --compile: the controller and the cost through torch.compile (controller.compile=true)
"""
from __future__ import annotations

import argparse
import os

import mujoco
import numpy as np
import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.app.runner import TaskCost
from torch_proxpi.prior_plan import PriorQuery
from torch_proxpi.priors.flow_matching.prior import load_flow_prior
from torch_proxpi.priors.flow_matching.task_config import fr3_task
from timing import interleaved_medians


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
    header = (f"{'planning dt':>11}{'substeps':>9}{'bare ms':>9}{'model ms':>9}{'update ms: prior first':>23}"
              f"{'beside':>8}{'outside %: prior first':>23}{'beside':>8}{'replans/s':>10} | outside MuJoCo, ms: "
              f"{'convert':>7}{'prior':>7}{'cost':>7}{'sampling+weights':>17}{'load':>6}")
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
        if model.sensors:  # the model's one more physics step, which reads the last boundary's sensors
            controls = np.concatenate((controls, controls[:, -1:]), axis=1)
        models = [model.models[0]] * d["K"]

        def replan(beside: bool):
            ctrl.nominal = task.initial_nominal(state, d["T"])
            ctrl(state, prior=PriorQuery(prior, state, env.scene) if beside else prior(state, env.scene))

        with torch.no_grad():  # as the app's runner: no autograd graph on the control path
            plan = prior(state, env.scene)
            predicted = model.rollout(state, samples)
            scores = cost.cost(state, predicted, samples, env.scene)
            load = os.getloadavg()[0]
            t = interleaved_medians({
                "bare": lambda: model._pool.rollout(models, model._datas, physics, controls),
                "model": lambda: model.rollout(state, samples),
                "first": lambda: replan(beside=False),
                "beside": lambda: replan(beside=True),
                "prior": lambda: prior(state, env.scene),
                "cost": lambda: cost.cost(state, predicted, samples, env.scene),
                "controller": lambda: ctrl.improve(lambda v: scores, ctrl.nominal, plan, ctrl.generators),
            }, args.repeats, warmup=3)
            load = (load + os.getloadavg()[0]) / 2
        ms = {k: 1e3 * v for k, v in t.items()}
        print(f"{dt:>11.3f}{model.substeps:>9d}{ms['bare']:>9.1f}{ms['model']:>9.1f}{ms['first']:>23.1f}"
              f"{ms['beside']:>8.1f}{100 * (1 - t['bare'] / t['first']):>23.1f}"
              f"{100 * (1 - t['bare'] / t['beside']):>8.1f}{1 / t['beside']:>10.1f} | {'':>19}"
              f"{ms['model'] - ms['bare']:>7.2f}{ms['prior']:>7.2f}{ms['cost']:>7.2f}{ms['controller']:>17.2f}"
              f"{load:>6.1f}")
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
