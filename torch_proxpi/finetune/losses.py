"""Fine-tuning losses on one replan: (output, state, scene) -> a scalar.

Through the controller (their gradient passes the MPPI weights):
- NominalTaskCost: the task cost of the improved nominal U_next, rolled out through the task's torch twin.
  Near ProxPI's fixed point grad_U S(U_next) = 2 alpha (U_p - U_next) (eq. 17), and dU_next/dU_p =
  (2 alpha / lambda) Cov_w(V), so this pulls U_p towards the improved nominal along the directions the
  weighted samples span, plus the task's own descent direction away from the fixed point.
- WeightedObjective: the scheme's own objective averaged under its weights, sum_k w_k J_k with
  J_k = S_k + alpha ||V_k - U_p||^2. It needs no twin (the S_k are the planning model's constants, MuJoCo's
  included); dw_k/dU_p = (2 alpha / lambda) w_k (V_k - U_next), so its gradient is
  (2 alpha / lambda) Cov_w(J, V) - 2 alpha (U_next - U_p): the nominal distillation's pull towards U_next
  plus a tilt towards the samples cheaper than the weighted mean. The proximal term bounds it below; the
  weighted task cost alone (without it) decreases without end as U_p runs off along the cheapest sample's
  direction, which wrecked the FR3 flow prior in two episodes (measured).
Without it (baselines; the controller's output is a constant label):
- ActionDistillation: behaviour cloning of the executed action, ||U_p[:, 0] - u||^2.
- NominalDistillation: the whole improved nominal as the label, ||U_p - U_next||^2 over the horizon.
"""
from __future__ import annotations

import torch
from torch import Tensor

from torch_proxpi.contract.planning import TwinPlanningModel
from torch_proxpi.contract.task import Scene, Task
from torch_proxpi.finetune.through_controller import ControllerOutput


class NominalTaskCost:
    """Mean over problems of S(U_next) on the differentiable twin (the plant's own cost, obstacles included)."""

    def __init__(self, task: Task):
        dynamics = task.dynamics()
        if dynamics is None:
            raise ValueError(f"NominalTaskCost rolls the improved nominal out through a torch twin, which task "
                             f"{task.name!r} lacks; use a distillation loss instead")
        self.task, self.dynamics = task, dynamics

    def __call__(self, output: ControllerOutput, state: Tensor, scene: Scene) -> Tensor:
        sequence = output.nominal.unsqueeze(1)  # [B, 1, T, nu]: one "sample" per problem
        model = TwinPlanningModel(self.dynamics, state.shape[-1], sequence.shape[-1])
        return self.task.cost(state, model.rollout(state, sequence), sequence, scene).mean()


class WeightedObjective:
    """Mean over problems of sum_k w_k J_k, the weights and the proximal term in the graph, the S_k constants.

    Samples of infinite cost (invalid) carry zero weight and are left out; a problem whose every sample
    is invalid keeps its nominal and contributes nothing.
    """

    def __call__(self, output: ControllerOutput, state: Tensor, scene: Scene) -> Tensor:
        objective = output.info["objective"]
        finite = torch.isfinite(objective.detach())
        expected = (output.info["weights"] * torch.where(finite, objective, torch.zeros_like(objective))).sum(-1)
        return torch.where(output.info["all_invalid"], torch.zeros_like(expected), expected).mean()


class ActionDistillation:
    """Mean squared error between the prior's first action and the executed one (a constant label)."""

    def __call__(self, output: ControllerOutput, state: Tensor, scene: Scene) -> Tensor:
        return (output.prior[:, 0] - output.action.detach()).square().sum(-1).mean()


class NominalDistillation:
    """Mean squared error between the prior's plan and the improved nominal, taken as a constant label."""

    def __call__(self, output: ControllerOutput, state: Tensor, scene: Scene) -> Tensor:
        return (output.prior - output.nominal.detach()).square().sum(dim=(-2, -1)).mean()


LOSSES = {"task_cost": NominalTaskCost, "weighted_objective": WeightedObjective, "distill_actions": ActionDistillation,
          "distill_nominal": NominalDistillation}
#: the losses whose gradient passes through the controller's update
THROUGH_CONTROLLER = ("task_cost", "weighted_objective")


def make_loss(name: str, task: Task):
    if name not in LOSSES:
        raise ValueError(f"finetune loss {name!r}: expected one of {sorted(LOSSES)}")
    return LOSSES[name](task) if name == "task_cost" else LOSSES[name]()
