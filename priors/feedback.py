"""A prior's feedback gain: the share of a state perturbation its plan follows, per horizon step.

    python -m torch_proxpi.priors.feedback task=fr3_obstacle task.ood=true prior=flow_plain [--delta 0.05]

Run it before choosing a scheme. The prior drives the simulated plant alone up to ``--at-step``; there its
state's configuration is nudged by ``delta`` along each joint (or slide) direction and along a sideways one
(a seeded random direction with the plant's current motion projected out), and the prior is re-queried.
Per horizon step t, with the nudge d (unit direction e):

    plan gain   g_t = (U_p(x + d)_t - U_p(x)_t) . e / |d|   where the actions are position targets of the
                nudged joints (FR3, Go2, G1): 1 = the plan moves with the state (it keeps every correction the
                controller made), 0 = it erases the nudge (it goes back to the plan it had).
    state gain  s_t = (X_t(x + d, U_p(x + d)) - X_t(x, U_p(x))) . e / |d|   for every prior, through the
                task's planning model: the share of the nudge still in the state t + 1 steps ahead when the
                re-queried plan is executed. For velocity or torque actions (nav2d, reach2d) it is the gain.
    passive     the same with the unperturbed plan U_p(x) executed from x + d: what the plant alone keeps.

A prior with gain near 1 over the horizon follows MPPI's corrections, so prior-centred sampling (warm-start,
Blend, GPC-CEM) accumulates them and can slip past an obstacle; near 0 it pulls every replan's samples back
onto its own path, and they can only leave it by the sampling noise. prior.requery_every > 1 is not applied:
between queries a plan does not see the state at all (gain 0 until the next query).
"""
from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.contract.prior import Prior
from torch_proxpi.contract.task import Scene, Task
from torch_proxpi.tasks.mujoco_state import FullPhysicsState

SIDEWAYS_SEED_OFFSET = 4_000_037
MOTION_WINDOW = 5  # control steps over which the plant's current motion is measured for the sideways direction
Rollout = Callable[[Tensor, Tensor], Tensor]  # states [N, nx], plans [N, T, nu] -> configurations [N, T, D]


@dataclass(frozen=True)
class Coordinates:
    """The nudged configuration coordinates: their names, state indices and, where the actions are position
    targets of them, the matching action indices (else None)."""

    names: tuple[str, ...]
    state_index: tuple[int, ...]
    action_index: tuple[int, ...] | None

    def __post_init__(self):
        if not self.names or len(self.names) != len(self.state_index):
            raise ValueError(f"coordinates: {len(self.names)} names for {len(self.state_index)} state indices")
        if self.action_index is not None and len(self.action_index) != len(self.names):
            raise ValueError(f"coordinates: {len(self.action_index)} action indices for {len(self.names)} joints")


def is_position_servo(model: mujoco.MjModel, actuator: int) -> bool:
    """A joint actuator whose control is the joint's target position (force kp (ctrl - q) - kv dq)."""
    gain, bias = model.actuator_gainprm[actuator], model.actuator_biasprm[actuator]
    return (int(model.actuator_trntype[actuator]) == int(mujoco.mjtTrn.mjTRN_JOINT)
            and int(model.actuator_gaintype[actuator]) == int(mujoco.mjtGain.mjGAIN_FIXED)
            and int(model.actuator_biastype[actuator]) == int(mujoco.mjtBias.mjBIAS_AFFINE)
            and gain[0] > 0 and np.isclose(bias[1], -gain[0]) and bias[0] == 0)


def mujoco_coordinates(model: mujoco.MjModel, full_physics_state: bool) -> Coordinates:
    """Every hinge and slide joint (a floating base is not nudged); the actions are position targets where
    each actuator is a position servo of one of them, in joint order."""
    offset = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME) if full_physics_state else 0
    joints = [j for j in range(model.njnt)
              if int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]
    if not joints:
        raise ValueError("model: no hinge or slide joint to nudge")
    names = tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}" for j in joints)
    servo_of = {int(model.actuator_trnid[a, 0]): a for a in range(model.nu) if is_position_servo(model, a)}
    targets = tuple(servo_of[j] for j in joints) if all(j in servo_of for j in joints) else None
    return Coordinates(names, tuple(offset + int(model.jnt_qposadr[j]) for j in joints), targets)


def directions(count: int, motion: Tensor, seeds: Sequence[int]) -> Tensor:
    """[B, count + 1, count] unit nudges: each coordinate, then a sideways one per problem (a seeded random
    direction with the plant's motion [B, count] projected out)."""
    batch = motion.shape[0]
    random = torch.stack([torch.randn(count, generator=torch.Generator().manual_seed(SIDEWAYS_SEED_OFFSET + int(s)),
                                      dtype=torch.float64) for s in seeds]).to(motion)
    speed = motion.norm(dim=-1, keepdim=True)
    along = torch.where(speed > 1e-9, motion / speed.clamp(min=1e-12), torch.zeros_like(motion))
    sideways = random - (random * along).sum(-1, keepdim=True) * along
    sideways = sideways / sideways.norm(dim=-1, keepdim=True)
    eye = torch.eye(count, dtype=motion.dtype, device=motion.device).expand(batch, count, count)
    return torch.cat([eye, sideways[:, None]], dim=1)


@torch.no_grad()
def feedback_gains(prior: Prior, states: Tensor, scene: Scene, coordinates: Coordinates, nudges: Tensor,
                   delta: float, rollout: Rollout | None) -> dict[str, Tensor]:
    """Gains per problem, nudge and horizon step, each [B, P, T].

    states [B, P + 1, nx]: B problems, each in P + 1 identical copies (row b * (P + 1) + p of ``scene`` and of
    the prior's batch); copy 0 stays, copy p is nudged by ``delta`` along nudges [B, P, D].
    rollout: the planning model's configurations along a plan; without it only the plan gain is measured.
    """
    batch, copies, nx = states.shape
    if nudges.shape[:2] != (batch, copies - 1) or nudges.shape[2] != len(coordinates.names):
        raise ValueError(f"nudges have shape {tuple(nudges.shape)}, expected [B={batch}, P={copies - 1}, "
                         f"D={len(coordinates.names)}]")
    if delta <= 0:
        raise ValueError(f"delta={delta}, expected a positive nudge size")
    index = torch.tensor(coordinates.state_index, device=states.device)
    nudged = states.clone()
    nudged[:, 1:, index] += delta * nudges.to(states)
    flat = nudged.reshape(batch * copies, nx)
    plans = prior(flat, scene)
    horizon = plans.shape[1]
    plans = plans.reshape(batch, copies, horizon, -1)
    gains: dict[str, Tensor] = {}

    def share(moved: Tensor) -> Tensor:  # moved [B, P, T, D] -> its share along the nudge [B, P, T]
        return (moved * nudges[:, :, None].to(moved)).sum(-1) / delta

    if coordinates.action_index is not None:
        targets = plans[..., list(coordinates.action_index)]
        gains["plan"] = share(targets[:, 1:] - targets[:, :1])
    if rollout is not None:
        own = rollout(flat, plans.reshape(batch * copies, horizon, -1)).reshape(batch, copies, horizon, -1)
        fixed = plans[:, :1].expand_as(plans).reshape(batch * copies, horizon, -1)
        held = rollout(flat, fixed).reshape(batch, copies, horizon, -1)
        gains["state"] = share(own[:, 1:] - own[:, :1])
        gains["passive"] = share(held[:, 1:] - held[:, :1])
    if not gains:
        raise ValueError("no gain to measure: the actions are no position targets and no planning model was given")
    return gains


def summary(gains: dict[str, Tensor], coordinates: Coordinates) -> dict:
    """Means over problems: per horizon step, over the joint nudges (mean, min, max over joints) and sideways."""
    out = {}
    for name, value in gains.items():
        per_nudge = value.mean(dim=0)  # [P, T]
        joints = per_nudge[:-1]
        out[name] = {"joints_mean": joints.mean(0).tolist(), "joints_min": joints.min(0).values.tolist(),
                     "joints_max": joints.max(0).values.tolist(), "sideways": per_nudge[-1].tolist(),
                     "per_joint": {n: per_nudge[i].tolist() for i, n in enumerate(coordinates.names)}}
    return out


# ---------------------------------------------------------------------------------------------- the command

def run_prior_to(task: Task, prior: Prior, seeds: Sequence[int], copies: int, at_step: int):
    """The simulated plant driven by the prior alone for ``at_step`` steps, each problem in ``copies`` identical
    copies (the same seed, so the same prior noise and history). Returns (env, states [B, copies, nx], motion)."""
    rows = [s for s in seeds for _ in range(copies)]
    env = task.render_env(rows)
    state = env.reset()
    prior.reset(env.batch_size, rows)
    history = [state]
    for _ in range(at_step):
        state = env.step(prior(state, env.scene)[:, 0].to(state.dtype))
        history.append(state)
    return env, state.reshape(len(seeds), copies, -1), history


def planning_rollout(task: Task, env, backend: str, coordinates: Coordinates):
    model = task.make_planning_model(env, backend, threads=1)
    index = list(coordinates.state_index)

    def rollout(states: Tensor, plans: Tensor) -> Tensor:
        predicted = model.rollout(states, plans[:, None].to(states.dtype))[:, 0]
        return predicted[..., index]

    return model, rollout


def plot(result: dict, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = {"plan": ("plan gain", "-"), "state": ("state gain (re-queried plan)", "--"),
              "passive": ("passive (plan not re-queried)", ":")}
    figure, axis = plt.subplots(figsize=(6, 3.6))
    for name, numbers in result.items():
        label, style = styles[name]
        steps = np.arange(1, len(numbers["joints_mean"]) + 1)
        line, = axis.plot(steps, numbers["joints_mean"], style, label=f"{label}: joints")
        axis.fill_between(steps, numbers["joints_min"], numbers["joints_max"], color=line.get_color(), alpha=0.12)
        axis.plot(steps, numbers["sideways"], style, marker="o", markersize=3, color=line.get_color(),
                  label=f"{label}: sideways")
    axis.axhline(0.0, color="0.6", linewidth=0.8)
    axis.axhline(1.0, color="0.6", linewidth=0.8)
    axis.set_xlabel("horizon step t")
    axis.set_ylabel("share of the nudge followed")
    axis.set_title(title, fontsize=9)
    axis.legend(fontsize=6, loc="best")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=150)
    plt.close(figure)


def compose_app_config(overrides: Sequence[str]):
    from hydra import compose, initialize_config_module

    with initialize_config_module(config_module="torch_proxpi.conf", version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides), return_hydra_config=True)


def measure(cfg, delta: float, at_step: int | None) -> tuple[dict, dict]:
    """(summary, settings) of the configured task and prior."""
    from hydra.utils import instantiate

    from torch_proxpi.priors.prior_config import learned_prior_config

    torch.set_num_threads(cfg.threads)
    task: Task = instantiate(cfg.task, _convert_="all")
    prior = instantiate(learned_prior_config(cfg.prior), task=task, horizon=cfg.controller.T)
    seeds = list(range(cfg.seed, cfg.seed + cfg.seeds))
    probe = task.render_env(seeds[:1])
    try:
        coordinates = mujoco_coordinates(probe.models[0], isinstance(probe.layout, FullPhysicsState))
    finally:
        probe.close()
    at_step = at_step if at_step is not None else max(MOTION_WINDOW, task.episode_steps // 7)
    if not MOTION_WINDOW <= at_step < task.episode_steps:
        raise ValueError(f"--at-step {at_step}: expected {MOTION_WINDOW} .. {task.episode_steps - 1} "
                         f"(within the episode, after {MOTION_WINDOW} steps of motion)")
    copies = len(coordinates.names) + 2
    env, states, history = run_prior_to(task, prior, seeds, copies, at_step)
    model, rollout = planning_rollout(task, env, cfg.controller.backend, coordinates)
    try:
        index = list(coordinates.state_index)
        first = lambda s: s.reshape(len(seeds), copies, -1)[:, 0, index]  # noqa: E731
        motion = first(history[-1]) - first(history[-1 - MOTION_WINDOW])
        nudges = directions(len(coordinates.names), motion.double(), seeds).to(states.dtype)
        gains = feedback_gains(prior, states, env.scene, coordinates, nudges, delta, rollout)
    finally:
        model.close()
        env.close()
    settings = {"delta": delta, "at_step": at_step, "seeds": seeds, "ood": bool(cfg.task.ood),
                "coordinates": list(coordinates.names), "position_targets": coordinates.action_index is not None,
                "backend": cfg.controller.backend, "requery_every_not_applied": cfg.prior.get("requery_every", 1)}
    return summary(gains, coordinates), settings


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="the app's config overrides: task=... prior=... seed=0 seeds=3")
    parser.add_argument("--delta", type=float, default=0.05, help="nudge size [rad or m]")
    parser.add_argument("--at-step", type=int, default=None,
                        help="control step of the nudge (default: 1/7 of the episode)")
    parser.add_argument("--out", type=Path, default=None, help="PNG (a .json beside it); default outputs/feedback/")
    args = parser.parse_args(argv)
    cfg = compose_app_config(["seeds=3", *args.overrides])
    choices = cfg.hydra.runtime.choices
    try:
        result, settings = measure(cfg, args.delta, args.at_step)
    except (ValueError, FileNotFoundError) as error:
        raise SystemExit(f"error: {error}") from None
    label = f"{choices.task}{'_ood' if settings['ood'] else ''}_{choices.prior}"
    out = args.out or Path("outputs/feedback") / f"{label}.png"
    plot(result, out, f"{label}: nudge {args.delta} at step {settings['at_step']}, seeds {settings['seeds']}")
    out.with_suffix(".json").write_text(json.dumps({"settings": settings, "gains": result}, indent=1))
    steps = len(next(iter(result.values()))["joints_mean"])
    actions = "position targets" if settings["position_targets"] else "not positions"
    print(f"{label}: nudge {args.delta} at step {settings['at_step']}, seeds {settings['seeds'][0]}.."
          f"{settings['seeds'][-1]}, actions are {actions}")
    print("t   " + "  ".join(f"{name}:joints {name}:sideways" for name in result))
    for t in range(steps):
        print(f"{t + 1:<3} " + "  ".join(f"{result[n]['joints_mean'][t]:>12.3f} {result[n]['sideways'][t]:>14.3f}"
                                         for n in result))
    print(f"-> {out}, {out.with_suffix('.json')}")


if __name__ == "__main__":
    main()
