"""The feedback-gain diagnostic on priors whose gain is known in closed form."""
from __future__ import annotations

import mujoco
import pytest
import torch
from torch import nn

from torch_proxpi.priors.feedback import Coordinates, directions, feedback_gains, mujoco_coordinates, summary

GAIN = torch.tensor([1.0, 0.8, 0.5, 0.25, 0.0])  # the share of the state each plan step keeps, g_t
TRACKING = 0.3  # first-order tracking of a position target per control step, k


class LinearPositionPrior(nn.Module):
    """U_t = g_t q + (1 - g_t) goal: a position-target plan whose feedback gain is g_t by construction."""

    horizon, action_dim, source_files = len(GAIN), 2, ()

    def forward(self, state, scene):
        q = state[:, None, :2]
        g = GAIN.to(state)[None, :, None]
        return g * q + (1.0 - g) * torch.tensor([1.0, -1.0]).to(state)


def tracking_rollout(states, plans):
    """x_{t+1} = x_t + k (u_t - x_t) of the position coordinates."""
    x, out = states[:, :2], []
    for t in range(plans.shape[1]):
        x = x + TRACKING * (plans[:, t] - x)
        out.append(x)
    return torch.stack(out, dim=1)


def copies_of(state, count):
    return state[:, None].expand(state.shape[0], count, state.shape[1]).clone()


COORDINATES = Coordinates(("q1", "q2"), (0, 1), (0, 1))


def test_plan_gain_of_a_linear_prior_is_its_coefficient():
    states = copies_of(torch.tensor([[0.2, 0.4, 0.0, 0.0], [0.0, -0.3, 0.1, 0.0]], dtype=torch.float64), 4)
    nudges = directions(2, torch.tensor([[1.0, 0.0], [1.0, 1.0]], dtype=torch.float64), seeds=[0, 1])
    gains = feedback_gains(LinearPositionPrior(), states, None, COORDINATES, nudges, 0.05,
                           tracking_rollout)
    assert gains["plan"].shape == (2, 3, 5)
    torch.testing.assert_close(gains["plan"], GAIN.double().expand(2, 3, 5))


def test_state_gain_follows_the_tracking_recursion_and_passive_decays():
    states = copies_of(torch.zeros(1, 4, dtype=torch.float64), 4)
    nudges = directions(2, torch.tensor([[0.0, 1.0]], dtype=torch.float64), seeds=[3])
    gains = feedback_gains(LinearPositionPrior(), states, None, COORDINATES, nudges, 0.1,
                           tracking_rollout)
    own, passive = [], []
    s, p = 1.0, 1.0
    for g in GAIN.tolist():  # s_{t+1} = (1 - k) s_t + k g_t; passive: the targets do not move, (1 - k)^(t+1)
        s, p = (1 - TRACKING) * s + TRACKING * g, (1 - TRACKING) * p
        own.append(s)
        passive.append(p)
    torch.testing.assert_close(gains["state"][0], torch.tensor([own] * 3, dtype=torch.float64))
    torch.testing.assert_close(gains["passive"][0], torch.tensor([passive] * 3, dtype=torch.float64))
    numbers = summary(gains, COORDINATES)
    assert numbers["plan"]["joints_mean"] == pytest.approx(GAIN.tolist())
    assert numbers["plan"]["per_joint"]["q2"] == pytest.approx(GAIN.tolist())


def test_sideways_nudge_is_a_unit_vector_across_the_motion():
    motion = torch.tensor([[1.0, 2.0, 0.0], [0.0, 0.0, 0.0]], dtype=torch.float64)
    nudges = directions(3, motion, seeds=[0, 1])
    assert nudges.shape == (2, 4, 3)
    torch.testing.assert_close(nudges[:, :3], torch.eye(3, dtype=torch.float64).expand(2, 3, 3))
    assert nudges[0, 3] @ motion[0] == pytest.approx(0.0, abs=1e-12)
    torch.testing.assert_close(nudges[:, 3].norm(dim=-1), torch.ones(2, dtype=torch.float64))
    torch.testing.assert_close(directions(3, motion, seeds=[0, 1]), nudges)  # seeded


def test_misshapen_nudges_and_bad_delta_are_refused():
    states = torch.zeros(1, 3, 4)
    with pytest.raises(ValueError, match="nudges have shape"):
        feedback_gains(LinearPositionPrior(), states, None, COORDINATES, torch.zeros(1, 2, 3), 0.1, None)
    with pytest.raises(ValueError, match="delta=0"):
        feedback_gains(LinearPositionPrior(), states, None, COORDINATES, torch.zeros(1, 2, 2), 0.0, None)


ARM = """<mujoco><worldbody>
  <body name="base"><freejoint/><geom size="0.1"/>
    <body name="a"><joint name="shoulder" type="hinge"/><geom size="0.05"/>
      <body name="b"><joint name="slider" type="slide"/><geom size="0.05"/></body></body></body>
  </worldbody><actuator>{actuators}</actuator></mujoco>"""


def test_position_servos_make_the_actions_position_targets_of_the_joints():
    model = mujoco.MjModel.from_xml_string(ARM.format(
        actuators='<position joint="slider" kp="50"/><position joint="shoulder" kp="100" kv="5"/>'))
    coordinates = mujoco_coordinates(model, full_physics_state=True)
    assert coordinates.names == ("shoulder", "slider")
    assert coordinates.state_index == (1 + 7, 1 + 8)  # time, then the free joint's 7 qpos
    assert coordinates.action_index == (1, 0)
    assert mujoco_coordinates(model, full_physics_state=False).state_index == (7, 8)


def test_torque_motors_leave_the_plan_gain_undefined():
    model = mujoco.MjModel.from_xml_string(ARM.format(
        actuators='<motor joint="shoulder"/><position joint="slider" kp="50"/>'))
    assert mujoco_coordinates(model, full_physics_state=True).action_index is None
    with pytest.raises(ValueError, match="no gain to measure"):
        feedback_gains(LinearPositionPrior(), torch.zeros(1, 3, 4), None,
                       Coordinates(("q1", "q2"), (0, 1), None), torch.zeros(1, 2, 2), 0.1, None)
