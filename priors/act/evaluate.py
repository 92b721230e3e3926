"""The ACT prior alone in MuJoCo: apply U_p[:, 0] at every control step from random starts, measure the end.

    python -m torch_proxpi.priors.act.evaluate --first-seed 0 --seeds 50
    python -m torch_proxpi.priors.act.evaluate --first-seed 1000 --seeds 50 --commanded switch

``--commanded switch`` hands the prior a scene commanding the switch target (0.4, 0.35, 0.336) m: the
prior has no target input, so it still goes to the training target.
"""
from __future__ import annotations

import argparse
import json
from collections.abc import Sequence

import mujoco
import numpy as np
import torch

from torch_proxpi.contract.task import Scene
from torch_proxpi.priors.act.prior import ACT_CHECKPOINT, ActPrior, checkpoint_files, load_policy
from torch_proxpi.tasks.fr3 import target_reach
from torch_proxpi.tasks.fr3.task import PoseScene

COMMANDED = {"training": target_reach.TARGET_POS, "switch": target_reach.SWITCH_TARGET_POS}


def commanded_scene(position: np.ndarray, batch_size: int) -> PoseScene:
    """The commanded pose: ``position`` with the training orientation, for every problem (the prior reads none)."""
    return PoseScene.commanded(position, batch_size)


@torch.no_grad()
def run_prior_alone(prior: ActPrior, seeds: Sequence[int], duration: float, scene: Scene) -> dict[str, np.ndarray]:
    """Episodes of ``duration`` s, one per seed: {"ee_pos" [B, N+1, 3], "pos_error", "rot_error" [B, N+1],
    "contact" [B, N+1] (any contact, floor or self)}.

    Errors are against the training target; the state fed to the prior is MuJoCo's full-physics state.
    """
    model = target_reach.load_model()
    datas = [mujoco.MjData(model) for _ in seeds]
    site, substeps = target_reach.site_id(model), target_reach.substeps(model)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros((len(seeds), mujoco.mj_stateSize(model, spec)))
    for data, seed in zip(datas, seeds):
        data.qpos[:] = target_reach.sample_start(model, seed, data)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
    prior.reset(len(seeds), list(seeds))
    record = {"ee_pos": [], "pos_error": [], "rot_error": [], "contact": []}

    def measure() -> None:
        record["ee_pos"].append(np.stack([d.site_xpos[site].copy() for d in datas]))
        errors = np.array([target_reach.pose_error(d, site) for d in datas])
        record["pos_error"].append(errors[:, 0])
        record["rot_error"].append(errors[:, 1])
        record["contact"].append(np.array([d.ncon > 0 for d in datas]))

    measure()
    for _ in range(round(duration / target_reach.CONTROL_DT)):
        for b, data in enumerate(datas):
            mujoco.mj_getState(model, data, state[b], spec)
        targets = prior(torch.from_numpy(state).to(torch.get_default_dtype()), scene)[:, 0].double().numpy()
        for data, target in zip(datas, targets):
            data.ctrl[:] = target
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            mujoco.mj_forward(model, data)
        measure()
    return {key: np.stack(values, axis=1) for key, values in record.items()}


def summary(result: dict[str, np.ndarray], commanded: np.ndarray) -> dict[str, float]:
    pos, rot = result["pos_error"][:, -1], np.degrees(result["rot_error"][:, -1])
    to_commanded = np.linalg.norm(result["ee_pos"][:, -1] - commanded, axis=-1)
    return {
        "seeds": int(pos.shape[0]),
        "final_pos_error_mm_mean": float(1e3 * pos.mean()), "final_pos_error_mm_median": float(1e3 * np.median(pos)),
        "final_pos_error_mm_max": float(1e3 * pos.max()),
        "final_rot_error_deg_mean": float(rot.mean()), "final_rot_error_deg_max": float(rot.max()),
        "seeds_within_1cm_1deg": int(((pos < 0.01) & (rot < 1.0)).sum()),
        "seeds_with_contact": int(result["contact"].any(axis=1).sum()),
        "initial_pos_error_mm_mean": float(1e3 * result["pos_error"][:, 0].mean()),
        "final_distance_to_commanded_mm_mean": float(1e3 * to_commanded.mean()),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default=None, help="checkpoint folder (default: the committed one)")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--duration", type=float, default=8.0, help="seconds (the switch happens at 8.3 s)")
    parser.add_argument("--commanded", choices=sorted(COMMANDED), default="training")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    folder = args.checkpoint or ACT_CHECKPOINT
    policy = load_policy(folder)
    prior = ActPrior(policy, horizon=policy.config.chunk_size, source_files=checkpoint_files(folder))
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    commanded = COMMANDED[args.commanded]
    result = run_prior_alone(prior, seeds, args.duration, commanded_scene(commanded, len(seeds)))
    print(json.dumps({"first_seed": args.first_seed, "commanded": args.commanded, "duration_s": args.duration,
                      **summary(result, commanded)}, indent=2))


if __name__ == "__main__":
    main()
