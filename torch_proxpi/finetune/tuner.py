"""One optimizer step on a prior's parameters per replan, from a loss on the controller's output."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import torch
from torch import Tensor

from torch_proxpi.contract.task import Scene
from torch_proxpi.finetune.through_controller import ControllerOutput, ThroughController

Loss = Callable[[ControllerOutput, Tensor, Scene], Tensor]  # (output, state, scene) -> scalar


@dataclass(frozen=True)
class TuningStep:
    action: Tensor  # [B, nu] to execute
    loss: float
    grad_norm: Optional[float]  # before clipping; None when no step was taken (autograd off)


def trainable_parameters(module: torch.nn.Module) -> list[torch.nn.Parameter]:
    parameters = [p for p in module.parameters() if p.requires_grad]
    if not parameters:
        raise ValueError(f"{type(module).__name__} has no trainable parameters to fine-tune")
    return parameters


class PriorFineTuner:
    """Closed-loop control that fine-tunes the prior as it goes.

    Every ``step`` replans once (the controller keeps its own nominal and noise), evaluates ``loss``
    on the output and, when autograd is on, takes one ``optimizer`` step on the prior's parameters.
    Under ``torch.no_grad()`` it only controls: no graph is recorded and no parameter changes.

    max_grad_norm: clip the gradient's global norm (None: no clipping).
    """

    def __init__(self, stepper: ThroughController, loss: Loss, optimizer: torch.optim.Optimizer,
                 max_grad_norm: Optional[float] = None):
        if max_grad_norm is not None and not max_grad_norm > 0:
            raise ValueError(f"max_grad_norm must be > 0 or None, got {max_grad_norm}")
        self.stepper, self.loss, self.optimizer = stepper, loss, optimizer
        self.max_grad_norm = max_grad_norm
        self.parameters = trainable_parameters(stepper.prior)

    def step(self, state: Tensor, scene: Scene) -> TuningStep:
        output = self.stepper.step(state, scene)
        loss = self.loss(output, state, scene)
        if not torch.is_grad_enabled():
            return TuningStep(output.action, float(loss), None)
        if not loss.requires_grad:
            raise ValueError(f"the fine-tuning loss does not depend on the prior's parameters under "
                             f"{type(self.stepper.controller.scheme).__name__} (a scheme that ignores the prior, "
                             f"or a loss on what it does not touch)")
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        norm = torch.nn.utils.clip_grad_norm_(self.parameters, self.max_grad_norm or float("inf"))
        self.optimizer.step()
        return TuningStep(output.action, float(loss.detach()), float(norm))
