"""MuJoCo Warp planning (controller.backend=warp) beside mujoco.rollout on every CPU core of the same machine.

    python benchmarks/bench_warp.py [--robots fr3_obstacle go2_rear g1_squat] [--batches 1 50] [--device cuda]
                                    [--K 128] [--T 40] [--repeats 5] [--threads N]

Per robot, at its Table I K and T (or --K / --T), for B problems planned in one batch (B seeds; the FR3's in
OOD, each seed its own sphere): the time of one replan's rollout and task cost, B x K x T x substeps physics
steps, on each backend. Reported: replans/s (problems replanned per second, B / time), physics steps/s, and
the projected wall time of that robot's 50-seed Table IV run (every scheme, 50 seeds in one batch, one replan
per control step: rollout and cost only, so a lower bound; the prior, sampling and plant add to it).

The first warp rollout of each model compiles MJWarp's kernels (cached by Warp afterwards); it is timed apart
and not counted. On a CPU, Warp's CPU device runs the kernels: a correctness path, not a fast one.
"""
from __future__ import annotations

import argparse
import os
import time

import mujoco
import torch
from hydra import compose, initialize_config_module
from hydra.utils import instantiate
from timing import median_seconds

# Table IV's schemes per robot: conf/experiment/ood_table_locomotion.yaml's seven; the FR3 adds residual_mppi.
TABLE_IV_SCHEMES = {"fr3_obstacle": 8, "go2_rear": 7, "g1_squat": 7}
TABLE_IV_SEEDS = 50


def make_task(name: str):
    with initialize_config_module("torch_proxpi.conf", version_base=None):
        cfg = compose("config", overrides=[f"task={name}", "task.ood=true"])
    return instantiate(cfg.task, _convert_="all"), cfg


def bench_robot(name: str, batches: list[int], device: torch.device, K: int | None, T: int | None,
                repeats: int, threads: int) -> list[dict]:
    task, cfg = make_task(name)
    K = K or int(cfg.task.controller_defaults.K)
    T = T or int(cfg.task.controller_defaults.T)
    rows = []
    for B in batches:
        env = task.make_env(list(range(B)), ood=True)
        state = env.reset()
        low, high = task.action_bounds()
        nominal = task.initial_nominal(state, T)
        generator = torch.Generator().manual_seed(0)
        actions = (nominal[:, None] + 0.05 * torch.randn(B, K, T, task.action_dim, generator=generator)).clamp(low, high)
        scene = env.scene
        for backend in ("mujoco", "warp"):
            model = task.make_planning_model(env, backend, threads=threads)
            on = device if backend == "warp" else torch.device("cpu")
            x, v, s = state.to(on), actions.to(on), scene.to(on)
            substeps = model.substeps
            compile_s = None
            if backend == "warp":
                start = time.perf_counter()
                model.rollout(x, v)
                compile_s = time.perf_counter() - start

            def replan():
                cost = task.cost(x, model.rollout(x, v), v, s)
                if on.type == "cuda":
                    torch.cuda.synchronize(on)
                return cost

            seconds = median_seconds(replan, repeats)
            model.close()
            steps = B * K * T * substeps
            table_iv_s = TABLE_IV_SCHEMES[name] * task.episode_steps * seconds * TABLE_IV_SEEDS / B
            rows.append({"robot": name, "backend": backend, "device": str(on) if backend == "warp" else f"{threads} threads",
                         "B": B, "K": K, "T": T, "ms": 1e3 * seconds, "replans_per_s": B / seconds,
                         "steps_per_s": steps / seconds, "table_iv_h": table_iv_s / 3600, "first_s": compile_s})
            print(format_row(rows[-1]), flush=True)
        env.close()
    return rows


def format_row(r: dict) -> str:
    first = f"{r['first_s']:8.1f}" if r["first_s"] is not None else f"{'':>8}"
    return (f"{r['robot']:>13} {r['backend']:>7} {r['device']:>11} {r['B']:>4} {r['K']:>4} {r['T']:>3} "
            f"{r['ms']:10.1f} {r['replans_per_s']:10.2f} {r['steps_per_s']:11.0f} {r['table_iv_h']:10.2f} {first}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["fr3_obstacle", "go2_rear", "g1_squat"],
                        choices=sorted(TABLE_IV_SCHEMES))
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 50], help="problems B planned in one batch")
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu",
                        help="the warp backend's device (the controller's)")
    parser.add_argument("--K", type=int, default=None, help="samples (default: the robot's Table I K)")
    parser.add_argument("--T", type=int, default=None, help="horizon (default: the robot's Table I T)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=os.cpu_count(), help="mujoco.rollout threads")
    args = parser.parse_args()
    torch.set_num_threads(1)
    device = torch.device(args.device)
    card = torch.cuda.get_device_name(device) if device.type == "cuda" else "Warp's CPU device"
    print(f"warp on {card}; mujoco.rollout on {args.threads} of {os.cpu_count()} CPU threads; mujoco "
          f"{mujoco.__version__}; median of {args.repeats} replans (rollout + cost)")
    print(f"{'robot':>13} {'backend':>7} {'device':>11} {'B':>4} {'K':>4} {'T':>3} {'ms/replan':>10} "
          f"{'replans/s':>10} {'steps/s':>11} {'TableIV h':>10} {'first s':>8}")
    for name in args.robots:
        bench_robot(name, args.batches, device, args.K, args.T, args.repeats, args.threads)


if __name__ == "__main__":
    main()
