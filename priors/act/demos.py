"""Record the ACT prior's demonstrations in MuJoCo as a local LeRobotDataset (nothing goes to the hub).

Every episode starts the FR3 at rest in a random configuration and runs the resolved-rate IK demonstrator
to the single training target. A frame is what the policy sees and does in one 50 Hz control period:
``observation.state`` the joint positions q, ``observation.environment_state`` the joint velocities dq
(ACT needs one non-image input besides the state), ``action`` the joint-position targets sent next.

    python -m torch_proxpi.priors.act.demos --root outputs/act/fr3_reach_demos --episodes 200

Demonstration seeds start at 100000, away from the evaluation seeds (0-49 and 1000-1049).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import datasets
import mujoco
import numpy as np

from torch_proxpi.priors.act.ik import ResolvedRateDemonstrator, solve_ik
from torch_proxpi.priors.act.lerobot_api import LeRobotDataset
from torch_proxpi.tasks.fr3 import target_reach

REPO_ID = "torch_proxpi/fr3_act_reach"
FIRST_DEMO_SEED = 100_000
TASK_TEXT = "move the FR3 flange to (0.5, 0, 0.336) m, pointing down"
STATE_KEY, ENV_STATE_KEY, ACTION_KEY = "observation.state", "observation.environment_state", "action"


def _joint_names(suffix: str) -> list[str]:
    return [f"fr3_joint{j + 1}.{suffix}" for j in range(target_reach.NUM_JOINTS)]


FEATURES = {
    STATE_KEY: {"dtype": "float32", "shape": (target_reach.NUM_JOINTS,), "names": _joint_names("pos")},
    ENV_STATE_KEY: {"dtype": "float32", "shape": (target_reach.NUM_JOINTS,), "names": _joint_names("vel")},
    ACTION_KEY: {"dtype": "float32", "shape": (target_reach.NUM_JOINTS,), "names": _joint_names("target")},
}


def rest_posture(model: mujoco.MjModel) -> np.ndarray:
    """The goal configuration the demonstrations settle in: IK of the training target from home."""
    return solve_ik(model, target_reach.home_qpos(model), target_reach.site_id(model),
                    target_reach.TARGET_POS, target_reach.TARGET_QUAT)


def demonstration(model: mujoco.MjModel, data: mujoco.MjData, demonstrator: ResolvedRateDemonstrator, seed: int,
                  steps: int) -> dict[str, np.ndarray]:
    """One episode from seed's random start: {key: [steps, 7] float32} for the three features."""
    q0 = target_reach.sample_start(model, seed, data)
    mujoco.mj_resetData(model, data)
    data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    demonstrator.reset(q0)
    substeps = target_reach.substeps(model)
    frames = {key: np.empty((steps, target_reach.NUM_JOINTS), dtype=np.float32) for key in FEATURES}
    for t in range(steps):
        frames[STATE_KEY][t] = data.qpos
        frames[ENV_STATE_KEY][t] = data.qvel
        frames[ACTION_KEY][t] = data.ctrl[:] = demonstrator(data)
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
    return frames


def record(root: Path, episodes: int, duration: float, first_seed: int = FIRST_DEMO_SEED) -> LeRobotDataset:
    """Write ``episodes`` demonstrations of ``duration`` seconds into a new LeRobotDataset at ``root``."""
    if episodes < 1 or duration <= 0:
        raise ValueError(f"episodes={episodes}, duration={duration}: expected at least one episode of positive length")
    if root.exists():
        raise FileExistsError(f"{root} exists; the dataset is written once: remove it or choose another --root")
    model = target_reach.load_model()
    data = mujoco.MjData(model)
    demonstrator = ResolvedRateDemonstrator(model, target_reach.site_id(model), target_reach.TARGET_POS,
                                            target_reach.TARGET_QUAT, rest_posture(model), target_reach.CONTROL_DT)
    fps = round(1.0 / target_reach.CONTROL_DT)
    dataset = LeRobotDataset.create(REPO_ID, fps=fps, features=FEATURES, root=root, robot_type="fr3",
                                    use_videos=False)
    steps = round(duration / target_reach.CONTROL_DT)
    for episode in range(episodes):
        frames = demonstration(model, data, demonstrator, first_seed + episode, steps)
        for t in range(steps):
            dataset.add_frame({key: frames[key][t] for key in FEATURES}, task=TASK_TEXT)
        dataset.save_episode()
    return dataset


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, required=True, help="new folder for the LeRobotDataset")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--duration", type=float, default=5.0, help="seconds per episode")
    parser.add_argument("--first-seed", type=int, default=FIRST_DEMO_SEED)
    args = parser.parse_args(argv)
    datasets.disable_progress_bars()  # one bar per saved episode otherwise
    start = time.perf_counter()
    dataset = record(args.root, args.episodes, args.duration, args.first_seed)
    print(f"wrote {dataset.num_episodes} episodes, {dataset.num_frames} frames to {args.root} "
          f"in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
