"""The flow model behind the Prior protocol: U_p [B, T, 7] from the plant's state and the commanded pose."""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch
from torch import Tensor, nn

from torch_proxpi.priors.flow_matching.checkpoint import DEFAULT_CHECKPOINT, load_flow
from torch_proxpi.priors.flow_matching.model import PlanFlow, condition_features
from torch_proxpi.tasks.fr3.kinematics import end_effector_pose, fr3_chain
from torch_proxpi.tasks.fr3.task import FR3ObstacleTask, PoseScene
from torch_proxpi.tasks.mujoco_task import PhysicsSlices

# The flow draws its own noise stream, never the draws of the controller it feeds.
FLOW_SEED_OFFSET = 2_000_003


def plan_condition(q: Tensor, dq: Tensor, goal_position: Tensor, goal_quat: Tensor) -> Tensor:
    """The flow's condition [B, 29] from the joint state and the commanded pose (end-effector pose by FK)."""
    ee_position, ee_rotation = end_effector_pose(fr3_chain(q.dtype, q.device), q)
    return condition_features(q, dq, goal_position, goal_quat, ee_position, ee_rotation)


class FlowPrior(nn.Module):
    """Each call integrates the flow from fresh noise (one generator per problem, seeded at reset)."""

    def __init__(self, flow: PlanFlow, layout: PhysicsSlices, source_files: tuple[Path, ...] = ()):
        super().__init__()
        self.flow = flow.eval()
        self.layout = layout
        self.horizon, self.action_dim = flow.horizon, flow.action_dim
        self.source_files = tuple(source_files)
        self.generators: list[torch.Generator] = []

    def reset(self, batch_size: int, seeds: Sequence[int]) -> None:
        if len(seeds) != batch_size:
            raise ValueError(f"got {len(seeds)} seeds for batch_size {batch_size}; expected one per problem")
        self.generators = [torch.Generator().manual_seed(FLOW_SEED_OFFSET + int(s)) for s in seeds]

    def forward(self, state: Tensor, scene: PoseScene) -> Tensor:
        if len(self.generators) != state.shape[0]:
            raise ValueError(f"state: {state.shape[0]} problems, but reset() seeded {len(self.generators)}; "
                             f"call reset(batch_size, seeds) first")
        q, dq = self.layout.qpos(state), self.layout.qvel(state)
        noise = torch.stack([torch.randn(self.horizon * self.action_dim, generator=g) for g in self.generators])
        condition = plan_condition(q, dq, scene.goal_position.to(q), scene.goal_quat.to(q))
        return self.flow.sample(condition, q, noise.to(q))


def load_flow_prior(task: FR3ObstacleTask, horizon: int, checkpoint: str | None = None,
                    allow_task_mismatch: bool = False) -> FlowPrior:
    """checkpoint: a path, or None for the package's priors/checkpoints/fr3_flow.pt.

    allow_task_mismatch: load it even where the task's plant or ID world differs from its training.
    """
    if not isinstance(task, FR3ObstacleTask):
        raise ValueError(f"prior=flow predicts FR3 joint-position plans; task {task.name!r} is not the FR3 obstacle reach")
    path = Path(checkpoint) if checkpoint is not None else DEFAULT_CHECKPOINT
    flow, _ = load_flow(path, task.prior_parameters(), allow_task_mismatch)
    if flow.horizon != horizon:
        raise ValueError(f"controller.T={horizon}, but the flow prior {path} predicts {flow.horizon}-step plans; "
                         f"set controller.T={flow.horizon} or retrain with --horizon {horizon}")
    return FlowPrior(flow, task.layout, source_files=(path,))
