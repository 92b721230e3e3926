"""A batched MuJoCo velocity-tracking environment of the Go2 or G1 for rsl-rl's ``OnPolicyRunner``.

Same robot model (trained PD, 0.005 s x 4 per 50 Hz step), observation (a deploy.yaml's terms) and action
map (target = offset + scale * a, in policy order) as the locomotion priors, so that a checkpoint it
trains loads through :func:`~torch_proxpi.priors.unitree.rsl_rl_policy.rsl_rl_prior` with the same
deploy.yaml. All environments step together through one persistent ``mujoco.rollout`` pool.

Rewards are Isaac Lab's flat velocity-task terms, each weighted and multiplied by the control period:
tracking of the commanded planar velocity and yaw rate (exp(-error^2 / 0.25)), and penalties on
vertical speed, roll/pitch rates, tilt, joint torques and action changes. An episode ends when the base
falls below half its standing height or tilts past 60 degrees (terminated) or after
``episode_seconds`` (timed out); a new episode starts standing, with a new command from the deploy
file's ranges.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import mujoco
import mujoco.rollout
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.priors.unitree.deploy import DeployConfig
from torch_proxpi.priors.unitree.observation import ObservationBuilder, projected_gravity
from torch_proxpi.priors.unitree.prior import check_plant_matches_training, policy_to_actuator
from torch_proxpi.tasks.unitree import PLANT_PHYSICS, QPOS_OFFSET, STATE_SPEC, UnitreeRobot, robot_model

try:
    from rsl_rl.env import VecEnv
    from tensordict import TensorDict
except ImportError as error:  # the `train` extra brings it
    raise ImportError("the velocity-tracking environment needs rsl-rl-lib: pip install 'torch-proxpi[train]'") from error


@dataclass(frozen=True)
class VelocityRewardWeights:
    """Weights of Isaac Lab's flat velocity task (each term is also multiplied by the control period)."""

    track_lin_vel_xy: float = 1.0
    track_ang_vel_z: float = 0.5
    lin_vel_z: float = -2.0
    ang_vel_xy: float = -0.05
    flat_orientation: float = -2.5
    joint_torques: float = -1e-5
    action_rate: float = -0.01
    tracking_sigma: float = 0.25  # [(m/s)^2], [(rad/s)^2]
    termination: float = -200.0  # once, on a fall


class VelocityTrackingEnv(VecEnv):
    """``num_envs`` robots tracking random velocity commands; actions are raw policy outputs [N, n] in policy order."""

    def __init__(self, robot: UnitreeRobot, deploy: DeployConfig, num_envs: int, episode_seconds: float = 20.0,
                 weights: VelocityRewardWeights = VelocityRewardWeights(), seed: int = 0, threads: int = 2,
                 joint_noise: float = 0.05):
        if deploy.command_ranges is None:
            raise ValueError(f"{deploy.path}: expected commands.base_velocity.ranges to sample commands from, found none")
        self.robot_model = robot_model(robot, PLANT_PHYSICS)
        check_plant_matches_training(deploy, self.robot_model)
        to_actuator = policy_to_actuator(deploy, self.robot_model)
        rm = self.robot_model
        self.num_envs = num_envs
        self.num_actions = deploy.num_joints
        self.max_episode_length = round(episode_seconds / rm.physics.control_dt)
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.device = "cpu"
        self.cfg = {"robot": robot.name, "num_envs": num_envs, "episode_seconds": episode_seconds,
                    "deploy": str(deploy.path), "weights": asdict(weights), "seed": seed, "joint_noise": joint_noise}
        self.weights = weights
        self.deploy = deploy
        self.joint_noise = joint_noise
        self._rng = np.random.default_rng(seed)
        self._actuator_to_policy = np.argsort(to_actuator)
        nq = rm.model.nq
        self._qvel_at = QPOS_OFFSET + nq
        self.observation = ObservationBuilder(
            deploy, qpos_at=QPOS_OFFSET, qvel_at=self._qvel_at, joint_qpos=QPOS_OFFSET + rm.joint_qpos[to_actuator],
            joint_qvel=self._qvel_at + rm.joint_qvel[to_actuator]).double()
        self._pool = mujoco.rollout.Rollout(nthread=threads)
        self._datas = [mujoco.MjData(rm.model) for _ in range(max(threads, 1))]
        self._models = [rm.model] * num_envs
        self._state = np.repeat(rm.standing_state()[None], num_envs, axis=0)
        self._commands = torch.zeros(num_envs, 3, dtype=torch.float64)
        self._last_action = torch.zeros(num_envs, self.num_actions, dtype=torch.float64)
        self._reset(torch.ones(num_envs, dtype=torch.bool))
        self._obs = self._observe()

    def get_observations(self) -> TensorDict:
        return TensorDict({"policy": self._obs.float()}, batch_size=[self.num_envs])

    def step(self, actions: Tensor) -> tuple[TensorDict, Tensor, Tensor, dict]:
        rm = self.robot_model
        raw = actions.detach().to("cpu", torch.float64)
        target = torch.as_tensor(self.deploy.action_offset) + torch.as_tensor(self.deploy.action_scale) * raw
        if self.deploy.action_clip is not None:
            clip = torch.as_tensor(self.deploy.action_clip)
            target = torch.clamp(target, clip[:, 0], clip[:, 1])
        ctrl = target[:, self._actuator_to_policy].numpy()
        controls = np.repeat(ctrl[:, None], rm.physics.substeps, axis=1)
        states, _ = self._pool.rollout(self._models, self._datas, self._state, controls)
        self._state = states[:, -1].copy()
        self.episode_length_buf += 1
        rewards, terms, fallen = self._rewards(torch.from_numpy(self._state), raw, torch.from_numpy(ctrl))
        self._last_action = raw
        time_outs = self.episode_length_buf >= self.max_episode_length
        dones = fallen | time_outs
        self._reset(dones)
        self._obs = self._observe()
        extras = {"time_outs": time_outs, "log": {f"/reward/{k}": v.mean().item() for k, v in terms.items()}}
        return self.get_observations(), rewards.float(), dones.long(), extras

    def close(self) -> None:
        self._pool.close()

    def _observe(self) -> Tensor:
        return self.observation(torch.from_numpy(self._state), self._last_action, self._commands)

    def _rewards(self, state: Tensor, raw: Tensor, ctrl: Tensor) -> tuple[Tensor, dict[str, Tensor], Tensor]:
        rm, w = self.robot_model, self.weights
        quat = state[:, QPOS_OFFSET + 3:QPOS_OFFSET + 7]
        gravity = projected_gravity(quat)  # base frame
        lin_vel = _rotate_to_base(quat, state[:, self._qvel_at:self._qvel_at + 3])
        ang_vel = state[:, self._qvel_at + 3:self._qvel_at + 6]
        q = state[:, QPOS_OFFSET + torch.tensor(rm.joint_qpos)]
        dq = state[:, self._qvel_at + torch.tensor(rm.joint_qvel)]
        torque = torch.tensor(rm.kp) * (ctrl - q) - torch.tensor(rm.kd) * dq
        fallen = (state[:, QPOS_OFFSET + 2] < 0.5 * rm.robot.standing_height) | (-gravity[:, 2] < math.cos(math.radians(60)))
        terms = {
            "track_lin_vel_xy": w.track_lin_vel_xy * torch.exp(
                -(self._commands[:, :2] - lin_vel[:, :2]).square().sum(-1) / w.tracking_sigma),
            "track_ang_vel_z": w.track_ang_vel_z * torch.exp(-(self._commands[:, 2] - ang_vel[:, 2]).square() / w.tracking_sigma),
            "lin_vel_z": w.lin_vel_z * lin_vel[:, 2].square(),
            "ang_vel_xy": w.ang_vel_xy * ang_vel[:, :2].square().sum(-1),
            "flat_orientation": w.flat_orientation * gravity[:, :2].square().sum(-1),
            "joint_torques": w.joint_torques * torque.square().sum(-1),
            "action_rate": w.action_rate * (raw - self._last_action).square().sum(-1),
        }
        dt = rm.physics.control_dt
        terms = {k: dt * v for k, v in terms.items()}
        terms["termination"] = w.termination * fallen.double()
        return sum(terms.values()), terms, fallen

    def _reset(self, rows: Tensor) -> None:
        """New episodes where ``rows`` [N] is true: standing, small joint noise, a fresh command."""
        index = rows.nonzero().flatten().numpy()
        if index.size == 0:
            return
        rm = self.robot_model
        state = np.repeat(rm.standing_state()[None], index.size, axis=0)
        state[:, QPOS_OFFSET + rm.joint_qpos] += self._rng.uniform(-self.joint_noise, self.joint_noise, (index.size, rm.nu))
        self._state[index] = state
        low, high = self.deploy.command_ranges[:, 0], self.deploy.command_ranges[:, 1]
        self._commands[index] = torch.from_numpy(self._rng.uniform(low, high, (index.size, 3)))
        self._last_action[index] = 0.0
        self.episode_length_buf[index] = 0
        self.observation.reset(rows)


def _rotate_to_base(quat_wxyz: Tensor, v: Tensor) -> Tensor:
    """R(q)^T v: a world-frame vector in the base frame; [..., 4], [..., 3] -> [..., 3]."""
    w, xyz = quat_wxyz[..., :1], quat_wxyz[..., 1:]
    t = 2.0 * torch.cross(-xyz, v, dim=-1)  # rotation by the conjugate quaternion
    return v + w * t + torch.cross(-xyz, t, dim=-1)
