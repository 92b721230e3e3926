"""The policy's observation, built from MuJoCo's full-physics state exactly as its deploy.yaml says.

Per term: value, clipped, scaled, pushed into the term's own history; the observation is each term's
history (oldest frame first) in file order. At the first frame after a reset every history is filled
with that frame, as Isaac Lab's circular buffer does. Joint terms are in policy order.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch import Tensor, nn

from torch_proxpi.priors.unitree.deploy import COMMAND_TERMS, DeployConfig


def projected_gravity(quat_wxyz: Tensor) -> Tensor:
    """R(q)^T [0, 0, -1]: gravity's direction in the base frame; quat [..., 4] -> [..., 3]."""
    w, x, y, z = quat_wxyz.unbind(-1)
    return -torch.stack((2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)), dim=-1)


class ObservationBuilder(nn.Module):
    """(state [B, nx], last_action [B, n]) -> observation [B, deploy.observation_size], with history.

    qpos_at:   index in the state vector of the base's qpos (x, y, z, qw, qx, qy, qz follow).
    qvel_at:   index of the base's qvel (linear then angular velocity; MuJoCo's free-joint angular
               velocity is in the base frame, as Isaac Lab's base_ang_vel).
    joint_qpos / joint_qvel: [n] state-vector index of each policy joint's position / velocity.
    command:   (vx, vy, wz) velocity command of every problem, unless a call passes its own [B, 3].
    """

    def __init__(self, deploy: DeployConfig, qpos_at: int, qvel_at: int, joint_qpos: Sequence[int],
                 joint_qvel: Sequence[int], command: Sequence[float] = (0.0, 0.0, 0.0)):
        super().__init__()
        n = deploy.num_joints
        if len(joint_qpos) != n or len(joint_qvel) != n:
            raise ValueError(f"joint_qpos, joint_qvel: expected {n} policy joints, "
                             f"got {len(joint_qpos)} and {len(joint_qvel)}")
        if len(command) != 3:
            raise ValueError(f"command: expected (vx, vy, wz), got {list(command)}")
        self.terms = deploy.observations
        self.size = deploy.observation_size
        dtype = torch.get_default_dtype()
        self.register_buffer("base_quat", torch.arange(qpos_at + 3, qpos_at + 7))
        self.register_buffer("base_ang_vel", torch.arange(qvel_at + 3, qvel_at + 6))
        self.register_buffer("joint_qpos", torch.as_tensor(np.asarray(joint_qpos), dtype=torch.long))
        self.register_buffer("joint_qvel", torch.as_tensor(np.asarray(joint_qvel), dtype=torch.long))
        self.register_buffer("default_joint_pos", torch.as_tensor(deploy.default_joint_pos, dtype=dtype))
        self.register_buffer("command", torch.as_tensor(command, dtype=dtype))
        for i, term in enumerate(self.terms):
            self.register_buffer(f"scale_{i}", torch.as_tensor(term.scale, dtype=dtype))
        self._history: list[Tensor] | None = None
        self._fresh: Tensor | None = None  # [B] bool: problems whose history the next frame refills

    def reset(self, rows: Tensor | None = None) -> None:
        """Forget the history (of the problems where ``rows`` [B] bool is true); their next frame fills it."""
        if rows is None or self._history is None:
            self._history = None
        else:
            self._fresh = self._fresh | rows.to(self._fresh.device)

    def raw_terms(self, state: Tensor, last_action: Tensor, command: Tensor | None = None) -> dict[str, Tensor]:
        """Each term's unscaled value, [B, size]."""
        joint_pos = state[:, self.joint_qpos]
        command = (self.command if command is None else command).to(state).expand(state.shape[0], 3)
        values = {
            "base_ang_vel": state[:, self.base_ang_vel],
            "projected_gravity": projected_gravity(state[:, self.base_quat]),
            "joint_pos_rel": joint_pos - self.default_joint_pos.to(state),
            "joint_vel_rel": state[:, self.joint_qvel],  # relative to the default velocity, zero
            "last_action": last_action.to(state),
        }
        values.update({name: command for name in COMMAND_TERMS})
        return values

    def forward(self, state: Tensor, last_action: Tensor, command: Tensor | None = None) -> Tensor:
        values = self.raw_terms(state, last_action, command)
        frames = []
        for i, term in enumerate(self.terms):
            v = values[term.name]
            if term.clip is not None:
                v = v.clamp(*term.clip)
            frames.append((v * getattr(self, f"scale_{i}").to(v)).detach())
        filled = [f[:, None].expand(-1, t.history, -1) for f, t in zip(frames, self.terms)]
        if self._history is None:
            self._history = filled
            self._fresh = torch.zeros(state.shape[0], dtype=torch.bool, device=state.device)
        elif self._history[0].shape[0] != state.shape[0]:
            raise ValueError(f"state: expected the {self._history[0].shape[0]} problems of the history, got "
                             f"{state.shape[0]}; reset() before a new batch")
        else:
            fresh = self._fresh[:, None, None]
            self._history = [torch.where(fresh, full, torch.cat((h[:, 1:], f[:, None]), dim=1))
                             for h, f, full in zip(self._history, frames, filled)]
            self._fresh = torch.zeros_like(self._fresh)
        return torch.cat([h.reshape(h.shape[0], -1) for h in self._history], dim=-1)
