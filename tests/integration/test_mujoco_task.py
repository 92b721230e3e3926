"""The generic MuJoCo platform on a toy position-servo arm: full-physics plant, planning with sensors."""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest
import torch
from torch import Tensor

from torch_proxpi.contract.task import EpisodeTrace, Scene
from torch_proxpi.tasks.metrics import progress
from torch_proxpi.tasks.mujoco_task import MujocoProblem, MujocoTask

pytestmark = pytest.mark.integration

ARM = """
<mujoco>
  <worldbody>
    <body name="link1">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.03" mass="1"/>
      <body name="link2" pos="0.5 0 0">
        <joint name="j2" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="0.5"/>
        <site name="tip" pos="0.4 0 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="j1" kp="40" kv="4"/>
    <position joint="j2" kp="20" kv="2"/>
  </actuator>
  <sensor>
    <framepos objtype="site" objname="tip"/>
  </sensor>
</mujoco>
"""


@dataclass(frozen=True)
class ArmScene(Scene):
    goal: Tensor  # [B, 3]


class ToyArm(MujocoTask):
    name = "toy_arm"
    action_dim = 2

    def __init__(self, planning_dt=0.01, **planning):
        super().__init__(control_dt=0.02, episode_steps=10, ood=False, plant={"timestep": 0.005},
                         planning={"timestep": planning_dt, **planning}, controller_defaults={"lam": 1.0})

    def build_spec(self, problem):
        spec = mujoco.MjSpec.from_string(ARM)
        if problem.model_key is not None:  # the obstacle, compiled in place
            spec.worldbody.add_geom(name="obstacle", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1, 0, 0],
                                    pos=list(problem.model_key))
        return spec

    def problems(self, seeds, ood):
        rng = [np.random.default_rng(s) for s in seeds]
        return [MujocoProblem((0.0, 0.55, 0.0) if ood else None, r.uniform(-1, 1, 2), np.zeros(2)) for r in rng]

    def make_scene(self, problems):
        return ArmScene(torch.zeros(len(problems), 3))

    def measure(self, model, data):
        return {"tip": data.site_xpos[0].copy()}

    def action_bounds(self):
        return -torch.full((2,), 3.0), torch.full((2,), 3.0)

    def cost(self, state, predicted, actions, scene):
        _, sensors = self.split_prediction(predicted)
        return (sensors - scene.goal[:, None, None]).norm(dim=-1).sum(-1)

    def progress(self, trace: EpisodeTrace, scene):
        errors = (trace.signals["tip"] - scene.goal[:, None]).norm(dim=-1)
        return progress(errors[:, 1:], errors[:, 0], trace.collided)


def test_the_plant_state_is_the_full_physics_state_and_the_trace_records_signals():
    task = ToyArm()
    env = task.make_env([0, 1, 2])
    state = env.reset()
    assert state.shape == (3, task.layout.size) and task.layout.size == 1 + 2 + 2
    assert torch.allclose(task.layout.qpos(state), torch.tensor(np.stack([p.qpos for p in env.problems]), dtype=state.dtype))
    for _ in range(4):
        state = env.step(torch.ones(3, 2))
    assert state[0, 0].item() == pytest.approx(4 * 0.02)  # the time entry advanced four control periods
    trace = env.trace()
    assert trace.states.shape == (3, 5, 5) and trace.signals["tip"].shape == (3, 5, 3)
    assert task.progress(trace, env.scene).shape == (3,)
    assert env.models[0] is env.models[1]  # equal model keys share one compiled model


def test_planning_at_the_plant_physics_predicts_the_plant_with_its_sensors():
    task = ToyArm(planning_dt=0.005)
    env = task.make_env([0, 1])
    env.reset()
    controls = torch.tensor(np.random.default_rng(0).uniform(-1, 1, (2, 6, 2)))
    with task.make_planning_model(env, "mujoco", threads=2) as model:
        predicted = model.rollout(torch.from_numpy(env.physics_states()), controls[:, None].expand(-1, 3, -1, -1).double())
    physics, sensors = task.split_prediction(predicted)
    for t in range(controls.shape[1]):
        env.step(controls[:, t])
    assert (physics[:, 0, -1] - torch.from_numpy(env.physics_states())).abs().max() < 1e-9
    assert torch.allclose(sensors[:, 0, -1], env.trace().signals["tip"][:, -1].double(), atol=1e-5)
    assert (predicted[:, 0] == predicted[:, 2]).all()


def test_a_coarser_planning_model_must_still_tile_the_control_period():
    assert ToyArm(planning_dt=0.01).planning.timestep == 0.01
    with pytest.raises(ValueError, match="control_dt: expected a positive multiple of the physics timestep 0.015"):
        ToyArm(planning_dt=0.015)


def test_the_planning_model_alone_takes_its_own_contact_settings():
    task = ToyArm(cone="pyramidal", impratio=1.0, iterations=5)
    problem = task.problems([0], ood=False)[0]
    plant, planning = task.compile(problem, task.plant), task.compile(problem, task.planning)
    assert (planning.opt.cone, planning.opt.impratio, planning.opt.iterations) == (mujoco.mjtCone.mjCONE_PYRAMIDAL, 1.0, 5)
    assert (plant.opt.cone, plant.opt.iterations) == (mujoco.mjtCone.mjCONE_PYRAMIDAL, 100)  # the model's own
    elliptic = ToyArm(cone="elliptic")
    assert elliptic.compile(problem, elliptic.planning).opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


@pytest.mark.parametrize("setting, message", [(dict(cone="round"), "cone: expected one of .* got 'round'"),
                                              (dict(impratio=0.5), "impratio: expected a ratio >= 1 or None, got 0.5")])
def test_bad_contact_settings_are_named(setting, message):
    with pytest.raises(ValueError, match=message):
        ToyArm(**setting)


def test_an_obstacle_compiled_in_place_is_hit():
    task = ToyArm()
    env = task.make_env([0, 1], ood=True)
    env.reset()
    for _ in range(10):  # swing link 1 through the obstacle at +y
        env.step(torch.tensor([[1.6, 0.0], [1.6, 0.0]]))
    assert env.collided().all() and (env.trace().collision_step > 0).all()
