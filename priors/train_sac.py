"""Train a task's obstacle-free SAC prior with stable-baselines3 and export the small torch checkpoint.

    python -m torch_proxpi.priors.train_sac task=nav2d
    python -m torch_proxpi.priors.train_sac task=reach2d total_timesteps=50000 seed=1

Configs: conf/train_sac.yaml with the app's own conf/task/<name>.yaml (one source for the plant)
and conf/sac_training/<name>.yaml (reward, budget). The checkpoint records the task parameters it
was trained on; its metadata the config, the wall time and the prior-only ID/OOD progress.
"""
from __future__ import annotations

import logging
import time
from pathlib import Path

import hydra
import stable_baselines3
import torch
from hydra.utils import instantiate, to_absolute_path
from omegaconf import DictConfig, OmegaConf
from stable_baselines3 import SAC
from stable_baselines3.common.monitor import Monitor

from torch_proxpi.contract.task import Task
from torch_proxpi.priors.checkpoint import CHECKPOINT_DIR
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.goal_env import GoalReachingGymEnv, GoalReward
from torch_proxpi.priors.prior_only import evaluate_both_worlds
from torch_proxpi.priors.sac_checkpoint import save_actor
from torch_proxpi.priors.sb3_export import actor_from_sb3
from torch_proxpi.priors.tanh_gaussian_actor import TanhGaussianActor

log = logging.getLogger(__name__)


def train_actor(task: Task, cfg: DictConfig) -> tuple[TanhGaussianActor, float]:
    """SB3 SAC on the task's ID world; returns the exported actor and the training wall time in seconds."""
    torch.set_num_threads(cfg.torch_threads)
    env = GoalReachingGymEnv(
        task,
        GoalReward(**cfg.sac_training.reward),
        episode_steps=task.episode_steps,
        first_episode_seed=cfg.first_episode_seed,
    )
    sac_kwargs = OmegaConf.to_container(cfg.sac, resolve=True)
    net_arch = sac_kwargs.pop("net_arch")
    model = SAC(
        "MlpPolicy",
        Monitor(env),
        policy_kwargs={"net_arch": net_arch},
        seed=cfg.seed,
        device="cpu",
        verbose=cfg.verbose,
        **sac_kwargs,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=cfg.total_timesteps)
    return actor_from_sb3(model), time.perf_counter() - start


def train_sac(cfg: DictConfig) -> Path:
    task: Task = instantiate(cfg.task, _convert_="all")
    actor, wall_s = train_actor(task, cfg)
    log.info("trained %s for %d steps in %.0f s", task.name, cfg.total_timesteps, wall_s)
    prior = ClosedLoopPolicyPrior(actor, task.dynamics(), task.observation, horizon=1)
    scores = evaluate_both_worlds(task, prior, cfg.eval.first_seed, cfg.eval.seeds)
    log.info("prior-only progress: %s", scores)
    output = Path(to_absolute_path(cfg.output)) if cfg.output is not None else CHECKPOINT_DIR / f"{task.name}_sac.pt"
    metadata = {
        "config": OmegaConf.to_container(cfg, resolve=True),
        "train_wall_s": wall_s,
        "prior_only": scores,
        "stable_baselines3": str(stable_baselines3.__version__),
        "torch": str(torch.__version__),
    }
    save_actor(output, actor, task.name, metadata, task.prior_parameters())
    log.info("wrote %s (%d bytes)", output, output.stat().st_size)
    return output


@hydra.main(version_base=None, config_path="pkg://torch_proxpi.conf", config_name="train_sac")
def main(cfg: DictConfig) -> None:
    train_sac(cfg)


if __name__ == "__main__":
    main()
