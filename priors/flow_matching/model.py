"""A conditional flow-matching model of FR3 joint-position plans, integrated with Euler steps.

The flow carries standard-normal noise x_0 to a normalised plan x_1 along straight paths
x_s = (1 - s) x_0 + s x_1 (rectified flow); the network learns the velocity x_1 - x_0 from
(x_s, s, condition). A plan is the next T joint-position targets as offsets from the current joint
positions, scaled per step and joint by the demonstrations' spread. Everything is batched torch, so
gradients reach the parameters and the inputs.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from torch_proxpi.tasks.fr3.kinematics import rotation_matrix, rotation_vector

# q (7), dq (7), goal position (3), goal rotation's first two columns (6), and the end effector's
# pose error: position (3) and rotation vector (3) from its pose now (forward kinematics of q) to the goal
CONDITION_DIM = 29


def condition_features(q: Tensor, dq: Tensor, goal_position: Tensor, goal_quat: Tensor,
                       ee_position: Tensor, ee_rotation: Tensor) -> Tensor:
    """[..., 29] raw condition from the joint state, the commanded pose and the end effector's pose now.

    The pose error is a function of (q, goal) already; handing it over spares the network learning the
    forward kinematics precisely enough to stop within millimetres of the target.
    """
    goal_rotation = rotation_matrix(goal_quat)
    rotation_error = rotation_vector(goal_rotation @ ee_rotation.transpose(-1, -2))
    return torch.cat((q, dq, goal_position, goal_rotation[..., :, 0], goal_rotation[..., :, 1],
                      goal_position - ee_position, rotation_error), dim=-1)


class VelocityField(nn.Module):
    """v(x_s, s, c): an MLP on the flattened plan, the flow time's Fourier features and the condition."""

    def __init__(self, plan_dim: int, condition_dim: int, hidden: int, layers: int, frequencies: int):
        super().__init__()
        self.register_buffer("frequencies", math.pi * 2.0 ** torch.arange(frequencies, dtype=torch.float32),
                             persistent=False)
        widths = [plan_dim + condition_dim + 2 * frequencies] + [hidden] * layers
        blocks: list[nn.Module] = []
        for a, b in zip(widths[:-1], widths[1:]):
            blocks += [nn.Linear(a, b), nn.SiLU()]
        self.net = nn.Sequential(*blocks, nn.Linear(hidden, plan_dim))

    def forward(self, x: Tensor, s: Tensor, condition: Tensor) -> Tensor:
        return self.net(torch.cat((x, condition, *self.time_features(s.to(x.dtype))), dim=-1))

    def time_features(self, s: Tensor) -> tuple[Tensor, Tensor]:
        angle = s[..., None] * self.frequencies.to(s.dtype)
        return torch.sin(angle), torch.cos(angle)

    def euler(self, x: Tensor, condition: Tensor, steps: int) -> Tensor:
        """x after ``steps`` Euler steps of dx/ds = v(x, s, condition) from s = 0 to 1.

        The same as stepping with :meth:`forward`, but the first layer's condition and time terms,
        the same at every step, are computed once: at one problem per replan the op count is the time.
        """
        first, rest = self.net[0], self.net[1:]
        plan_dim, condition_dim = x.shape[-1], condition.shape[-1]
        plan_weight = first.weight[:, :plan_dim]
        condition_weight = first.weight[:, plan_dim:plan_dim + condition_dim]
        time_weight = first.weight[:, plan_dim + condition_dim:]
        ds = 1.0 / steps
        s = torch.arange(steps, dtype=x.dtype, device=x.device) * ds
        time_terms = torch.cat(self.time_features(s), dim=-1) @ time_weight.T  # [steps, hidden]
        constant = condition @ condition_weight.T + first.bias  # [B, hidden]
        for k in range(steps):
            x = x + ds * rest(x @ plan_weight.T + constant + time_terms[k])
        return x


class PlanFlow(nn.Module):
    """Conditional flow over plans U [B, T, nu]; normalisation statistics live in buffers."""

    def __init__(self, horizon: int, action_dim: int = 7, hidden: int = 256, layers: int = 3,
                 frequencies: int = 8, euler_steps: int = 10):
        super().__init__()
        self.horizon, self.action_dim, self.euler_steps = horizon, action_dim, euler_steps
        self.architecture = {"horizon": horizon, "action_dim": action_dim, "hidden": hidden, "layers": layers,
                             "frequencies": frequencies, "euler_steps": euler_steps}
        self.field = VelocityField(horizon * action_dim, CONDITION_DIM, hidden, layers, frequencies)
        self.register_buffer("condition_mean", torch.zeros(CONDITION_DIM))
        self.register_buffer("condition_std", torch.ones(CONDITION_DIM))
        self.register_buffer("offset_std", torch.ones(horizon, action_dim))

    def set_statistics(self, conditions: Tensor, offsets: Tensor) -> None:
        """From training data: raw conditions [N, 29] and plan offsets U - q [N, T, nu]."""
        self.condition_mean.copy_(conditions.mean(0))
        self.condition_std.copy_(conditions.std(0).clamp(min=1e-3))
        self.offset_std.copy_(offsets.std(0).clamp(min=1e-3))

    def normalise(self, condition: Tensor, q: Tensor, plan: Tensor) -> tuple[Tensor, Tensor]:
        """(normalised condition [B, 29], normalised flat plan [B, T * nu])."""
        c = (condition - self.condition_mean) / self.condition_std
        x = (plan - q[:, None]) / self.offset_std
        return c, x.flatten(1)

    def loss(self, condition: Tensor, q: Tensor, plan: Tensor, generator: torch.Generator | None = None) -> Tensor:
        """Flow-matching loss of a batch: raw condition [B, 29], q [B, nu], demonstrated plan [B, T, nu]."""
        c, x1 = self.normalise(condition, q, plan)
        x0 = torch.randn(x1.shape, generator=generator, dtype=x1.dtype, device=x1.device)
        s = torch.rand(x1.shape[0], generator=generator, dtype=x1.dtype, device=x1.device)
        xs = (1 - s[:, None]) * x0 + s[:, None] * x1
        return (self.field(xs, s, c) - (x1 - x0)).square().mean()

    def sample(self, condition: Tensor, q: Tensor, noise: Tensor) -> Tensor:
        """Plans [B, T, nu] from raw condition [B, 29], current q [B, nu] and noise [B, T * nu] (Euler steps)."""
        c = (condition - self.condition_mean) / self.condition_std
        x = self.field.euler(noise, c, self.euler_steps)
        return q[:, None] + x.view(-1, self.horizon, self.action_dim) * self.offset_std
