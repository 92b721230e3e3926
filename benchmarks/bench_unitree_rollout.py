"""Time one replan's rollouts of the Go2 (K=128) and G1 (K=64) with ``mujoco.rollout``, T=40.

Samples are the standing targets plus i.i.d. noise of Table I's sigma, each held for the physics
sub-steps of a control step, from a standing state settled on the floor. Prints milliseconds per
replan and physics steps per second for the planning physics (0.01 s x 2) and, for comparison, the
plant physics (0.005 s x 4), and the prior's cost per control step (one policy evaluation).

    python benchmarks/bench_unitree_rollout.py [--threads 2] [--repeats 10]
"""
from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.rollout
import numpy as np
import torch

from torch_proxpi.tasks.unitree import G1, GO2, PLANNING_PHYSICS, PLANT_PHYSICS, STATE_SPEC, PhysicsSettings, robot_model

T = 40
SETUPS = ((GO2, 128, 0.10), (G1, 64, 0.03))  # robot, K, sigma (Table I; G1's largest per-group sigma)


def settled_state(robot, seconds: float = 0.5) -> np.ndarray:
    """The standing pose after ``seconds`` of holding its targets on the plant: feet in contact."""
    rm = robot_model(robot, PLANT_PHYSICS)
    data = mujoco.MjData(rm.model)
    data.qpos[:] = rm.standing_qpos
    data.ctrl[:] = rm.standing_ctrl
    for _ in range(round(seconds / rm.model.opt.timestep)):
        mujoco.mj_step(rm.model, data)
    state = np.empty(rm.state_size)
    mujoco.mj_getState(rm.model, data, state, STATE_SPEC)
    state[0] = 0.0
    return state


def time_rollout(robot, physics: PhysicsSettings, K: int, sigma: float, threads: int, repeats: int) -> float:
    rm = robot_model(robot, physics)
    rng = np.random.default_rng(0)
    x0 = np.repeat(settled_state(robot)[None], K, axis=0)
    targets = rm.standing_ctrl + sigma * rng.standard_normal((K, T, rm.nu))
    controls = np.repeat(np.clip(targets, rm.ctrl_low, rm.ctrl_high), physics.substeps, axis=1)
    models = [rm.model] * K
    datas = [mujoco.MjData(rm.model) for _ in range(threads)]
    with mujoco.rollout.Rollout(nthread=threads) as pool:
        pool.rollout(models, datas, x0, controls)  # warm-up
        start = time.perf_counter()
        for _ in range(repeats):
            pool.rollout(models, datas, x0, controls)
        return (time.perf_counter() - start) / repeats


def time_prior(robot, repeats: int) -> float:
    from torch_proxpi.priors.unitree import locomotion_prior

    prior = locomotion_prior(robot, horizon=T)
    prior.reset(1, [0])
    state = torch.as_tensor(settled_state(robot), dtype=torch.float32)[None]
    with torch.no_grad():
        prior(state)
        start = time.perf_counter()
        for _ in range(repeats):
            prior(state)
    return (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--no-prior", action="store_true", help="skip timing the policy (no policy files needed)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"mujoco {mujoco.__version__}, nthread={args.threads}, T={T}")
    for robot, K, sigma in SETUPS:
        for label, physics in (("planning", PLANNING_PHYSICS), ("plant", PLANT_PHYSICS)):
            seconds = time_rollout(robot, physics, K, sigma, args.threads, args.repeats)
            steps = K * T * physics.substeps
            print(f"{robot.name:4s} K={K:3d} {label:8s} {physics.timestep} s x {physics.substeps}: "
                  f"{1e3 * seconds:7.1f} ms per replan, {steps / seconds / 1e3:6.1f}k physics steps/s")
        if not args.no_prior:
            print(f"{robot.name:4s} prior forward: {1e3 * time_prior(robot, 20 * args.repeats):.3f} ms per control step")


if __name__ == "__main__":
    main()
