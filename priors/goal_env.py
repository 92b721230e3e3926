"""A gymnasium view of one episode of a task's Env, for training the obstacle-free SAC prior.

Each episode builds a fresh single-problem Env in the ID (obstacle-free) world from the next
seed of a stream, so start and goal change every episode. The stream starts far above the
evaluation seeds (0, 1, ...) so the prior is never scored on a start/goal it trained on.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch

from torch_proxpi.contract.task import Env, Task

# Distance between the seed streams of two training seeds: more episodes than any run has.
SEED_STRIDE = 1_000_000


@dataclass(frozen=True)
class GoalReward:
    """r = progress * (e_prev - e) - distance * e - control * |a / half_range|^2 + precision * exp(-e / precision_length).

    The last term is a dense success bonus: its slope near the goal is what makes the policy
    close the final centimetres instead of stopping short where the distance term is flat.
    """

    progress: float
    distance: float
    control: float
    precision: float
    precision_length: float


class GoalReachingGymEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, task: Task, reward: GoalReward, episode_steps: int, first_episode_seed: int):
        super().__init__()
        if episode_steps < 1:
            raise ValueError(f"episode_steps={episode_steps}, expected a positive number of control steps")
        self.task = task
        self.reward = reward
        self.episode_steps = int(episode_steps)
        self.first_episode_seed = int(first_episode_seed)
        self._episode_seeds = itertools.count(self.first_episode_seed)
        low, high = task.action_bounds()
        self._half_range = ((high - low) / 2).double().numpy()
        self.action_space = gym.spaces.Box(low.numpy().astype(np.float32), high.numpy().astype(np.float32))
        probe = task.make_env([self.first_episode_seed], ood=False)
        obs_dim = self._observe(probe, probe.reset()).shape[0]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(obs_dim,), dtype=np.float32)
        self._env: Env | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._episode_seeds = itertools.count(self.first_episode_seed + seed * SEED_STRIDE)
        self._env = self.task.make_env([next(self._episode_seeds)], ood=False)
        state = self._env.reset()
        self._state_dtype = state.dtype
        self._error = float(self.task.position_error(self._env)[0])
        self._steps = 0
        return self._observe(self._env, state), {}

    def step(self, action: np.ndarray):
        if self._env is None:
            raise RuntimeError("step() called before reset()")
        action = np.clip(action, self.action_space.low, self.action_space.high)
        state = self._env.step(torch.as_tensor(action, dtype=self._state_dtype).reshape(1, -1))
        error = float(self.task.position_error(self._env)[0])
        weights = self.reward
        reward = (
            weights.progress * (self._error - error)
            - weights.distance * error
            - weights.control * float(np.sum((action / self._half_range) ** 2))
            + weights.precision * float(np.exp(-error / weights.precision_length))
        )
        self._error = error
        self._steps += 1
        truncated = self._steps >= self.episode_steps
        return self._observe(self._env, state), reward, False, truncated, {"position_error": error}

    def _observe(self, env: Env, state: torch.Tensor) -> np.ndarray:
        return self.task.observation(state, env.scene)[0].detach().cpu().numpy().astype(np.float32)
