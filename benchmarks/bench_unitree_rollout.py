"""Time one replan's rollouts of the Go2 (K=128) and G1 (K=64) with ``mujoco.rollout``, T=40.

The start is the robot after 1 s of its velocity policy at zero command (standing, feet in contact);
samples are the policy's current targets plus i.i.d. noise of Table I's sigma, each held for the
physics sub-steps of a control step (a fixed target topples the G1 within ~1 s, and fallen samples
touch the floor with meshes, which costs more: the mean final base height says how many stayed up).
Prints milliseconds per replan and physics steps per second for the planning physics (0.01 s x 2)
beside the same with MuJoCo's default pyramidal cone and impratio 1, and the plant physics
(0.005 s x 4); then the prior's cost per control step. Steps per CPU second (all threads) say what
the physics costs when other processes share the cores; times per replan need the cores to itself.

    python benchmarks/bench_unitree_rollout.py [--threads 2] [--repeats 10]
"""
from __future__ import annotations

import argparse
import time

import mujoco
import mujoco.rollout
import numpy as np
import torch

from torch_proxpi.priors.unitree import LocomotionPrior, locomotion_prior
from torch_proxpi.tasks.unitree import (
    G1, GO2, PLANNING_PHYSICS, PLANT_PHYSICS, QPOS_OFFSET, STATE_SPEC, RobotPhysics, robot_model,
)

T = 40
SETUPS = ((GO2, 128, 0.10), (G1, 64, 0.03))  # robot, K, sigma (Table I; G1's largest per-group sigma)
VARIANTS = (
    ("planning", PLANNING_PHYSICS),
    ("planning, pyramidal cone, impratio 1", RobotPhysics(0.01, 2, cone="pyramidal", impratio=1.0)),
    ("plant", PLANT_PHYSICS),
)


def policy_standing(robot, seconds: float = 1.0) -> tuple[LocomotionPrior, np.ndarray, np.ndarray]:
    """(prior, state, the policy's current targets) after ``seconds`` of the policy alone on the plant."""
    rm = robot_model(robot, PLANT_PHYSICS)
    data = mujoco.MjData(rm.model)
    data.qpos[:] = rm.standing_qpos
    prior = locomotion_prior(robot, horizon=T)
    prior.reset(1, [0])
    state = np.empty(rm.state_size)
    with torch.no_grad():
        for _ in range(round(seconds / rm.physics.control_dt)):
            mujoco.mj_getState(rm.model, data, state, STATE_SPEC)
            data.ctrl[:] = prior(torch.tensor(state, dtype=torch.float32)[None])[0, 0].numpy()
            for _ in range(rm.physics.substeps):
                mujoco.mj_step(rm.model, data)
    mujoco.mj_getState(rm.model, data, state, STATE_SPEC)
    return prior, state, data.ctrl.copy()


def time_rollout(robot, physics: RobotPhysics, K: int, sigma: float, threads: int, repeats: int,
                 start: np.ndarray, targets: np.ndarray) -> tuple[float, float, float]:
    """(wall seconds per replan, CPU seconds per replan over all threads, mean final base height)."""
    rm = robot_model(robot, physics)
    rng = np.random.default_rng(0)
    x0 = np.repeat(start[None], K, axis=0)
    samples = targets + sigma * rng.standard_normal((K, T, rm.nu))
    controls = np.repeat(np.clip(samples, rm.ctrl_low, rm.ctrl_high), physics.substeps, axis=1)
    models = [rm.model] * K
    datas = [mujoco.MjData(rm.model) for _ in range(threads)]
    with mujoco.rollout.Rollout(nthread=threads) as pool:
        states, _ = pool.rollout(models, datas, x0, controls)  # warm-up
        begin, cpu = time.perf_counter(), time.process_time()
        for _ in range(repeats):
            pool.rollout(models, datas, x0, controls)
        seconds, cpu = (time.perf_counter() - begin) / repeats, (time.process_time() - cpu) / repeats
    return seconds, cpu, float(states[:, -1, QPOS_OFFSET + 2].mean())


def time_prior(prior: LocomotionPrior, state: np.ndarray, repeats: int) -> float:
    x = torch.tensor(state, dtype=torch.float32)[None]
    with torch.no_grad():
        begin = time.perf_counter()
        for _ in range(repeats):
            prior(x)
    return (time.perf_counter() - begin) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"mujoco {mujoco.__version__}, nthread={args.threads}, T={T}")
    for robot, K, sigma in SETUPS:
        prior, start, targets = policy_standing(robot)
        for label, physics in VARIANTS:
            seconds, cpu, height = time_rollout(robot, physics, K, sigma, args.threads, args.repeats, start, targets)
            steps = K * T * physics.substeps
            print(f"{robot.name:4s} K={K:3d} {physics.timestep} s x {physics.substeps} ({label}): "
                  f"{1e3 * seconds:7.1f} ms per replan, {steps / seconds / 1e3:5.1f}k physics steps/s; "
                  f"{steps / cpu / 1e3:5.1f}k steps per CPU second; final base height {height:.3f} m "
                  f"(start {start[QPOS_OFFSET + 2]:.3f} m)")
        print(f"{robot.name:4s} prior forward: {1e3 * time_prior(prior, start, 20 * args.repeats):.3f} ms per control step")


if __name__ == "__main__":
    main()
