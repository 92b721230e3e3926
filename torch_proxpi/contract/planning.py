"""Planning models: the torch twin looped over the horizon, and the input checks they share."""
from __future__ import annotations

import torch
from torch import Tensor

from torch_proxpi.contract.task import Dynamics
from torch_proxpi.validation import check_shape


def check_rollout_inputs(state: Tensor, actions: Tensor, state_dim: int, action_dim: int) -> None:
    check_shape("state", state, B=None, nx=state_dim)
    check_shape("actions", actions, B=state.shape[0], K=None, T=None, nu=action_dim)


def check_backend(task_name: str, backend: str, backends: tuple[str, ...]) -> None:
    if backend not in backends:
        raise ValueError(f"controller.backend: task {task_name!r} offers {list(backends)}, got {backend!r}")


class TwinPlanningModel:
    """Rolls [B, K, T, nu] control sequences through a torch twin, on the inputs' device and dtype."""

    #: torch ops only, so torch.compile can trace the rollout (``controller.compile=true``)
    traceable = True

    def __init__(self, dynamics: Dynamics, state_dim: int, action_dim: int):
        self.dynamics = dynamics
        self.state_dim = state_dim
        self.action_dim = action_dim

    def rollout(self, state: Tensor, actions: Tensor) -> Tensor:
        check_rollout_inputs(state, actions, self.state_dim, self.action_dim)
        B, K, T, _ = actions.shape
        x = state.to(actions.dtype)[:, None, :].expand(B, K, self.state_dim)
        states = []
        for t in range(T):
            x = self.dynamics.step(x, actions[:, :, t])
            states.append(x)
        return torch.stack(states, dim=2)

    def close(self) -> None:
        """Nothing to release."""
