"""The Go2 and G1 models: trained position PD, training-closer joints and contacts, physics settings, maps."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from torch_proxpi.tasks.unitree import (
    G1, GO2, PLANNING_PHYSICS, PLANT_PHYSICS, QPOS_OFFSET, RobotPhysics, robot_model, robot_named, robot_spec,
)

ROBOTS = (GO2, G1)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_actuators_are_position_pd_with_the_trained_gains(robot):
    rm = robot_model(robot)
    m = rm.model
    assert (m.actuator_gaintype == mujoco.mjtGain.mjGAIN_FIXED).all()
    assert (m.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE).all()
    for a, joint in enumerate(rm.actuator_joints):
        kp, kd = robot.joint_gains(joint)
        assert m.actuator_gainprm[a, 0] == kp
        np.testing.assert_array_equal(m.actuator_biasprm[a, :3], [0.0, -kp, -kd])
        # targets are limited to the joint's range
        np.testing.assert_allclose(m.actuator_ctrlrange[a], m.jnt_range[m.actuator_trnid[a, 0]])
    assert m.actuator_ctrllimited.all()


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_actuator_force_is_kp_error_minus_kd_velocity(robot):
    rm = robot_model(robot)
    m, d = rm.model, mujoco.MjData(rm.model)
    rng = np.random.default_rng(0)
    d.qpos[:] = rm.standing_qpos
    d.qvel[rm.joint_qvel] = rng.normal(0.0, 0.5, rm.nu)
    d.ctrl[:] = rm.standing_ctrl + rng.normal(0.0, 0.05, rm.nu)
    mujoco.mj_forward(m, d)
    expected = rm.kp * (d.ctrl - d.qpos[rm.joint_qpos]) - rm.kd * d.qvel[rm.joint_qvel]
    np.testing.assert_allclose(d.actuator_force, expected, rtol=1e-9, atol=1e-9)


def test_go2_keeps_its_motor_torque_limits_as_force_limits():
    m = robot_model(GO2).model
    limits = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}
    for a in range(m.nu):
        limit = limits[m.actuator(a).name.split("_")[1]]
        np.testing.assert_array_equal(m.actuator_forcerange[a], [-limit, limit])
    assert m.actuator_forcelimited.all()


def test_go2_joints_and_feet_are_closer_to_training():
    rm = robot_model(GO2)
    m = rm.model
    np.testing.assert_array_equal(m.dof_damping[rm.joint_qvel], 0.0)
    np.testing.assert_array_equal(m.dof_frictionloss[rm.joint_qvel], 0.01)
    for foot in GO2.foot_geoms:
        assert m.geom(foot).condim[0] == 3


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_contacts_are_elliptic_with_high_impratio_and_damping_implicit(robot):
    opt = robot_model(robot).model.opt
    assert opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert opt.impratio == 100.0
    assert opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def test_physics_settings_reach_the_model_and_each_configuration_compiles_once():
    plant, planning = robot_model(GO2, PLANT_PHYSICS), robot_model(GO2, PLANNING_PHYSICS)
    assert plant.model.opt.timestep == 0.005 and plant.physics.substeps == 4
    assert planning.model.opt.timestep == 0.01 and planning.physics.substeps == 2
    assert plant.physics.control_dt == pytest.approx(0.02) == planning.physics.control_dt
    assert robot_model(GO2, RobotPhysics(0.005, 4)) is plant
    coarse = robot_model(GO2, RobotPhysics(0.01, 2, iterations=4, ls_iterations=8, cone="pyramidal", impratio=1))
    opt = coarse.model.opt
    assert (opt.iterations, opt.ls_iterations, opt.cone, opt.impratio) == (4, 8, mujoco.mjtCone.mjCONE_PYRAMIDAL, 1)


def test_robot_spec_is_the_robot_without_a_timestep_for_the_generic_mujoco_task():
    spec = robot_spec(G1, cone="pyramidal", impratio=1.0)
    spec.option.timestep = 0.005  # what MujocoTask.compile sets
    m = spec.compile()
    assert (m.opt.cone, m.opt.impratio) == (mujoco.mjtCone.mjCONE_PYRAMIDAL, 1.0)
    np.testing.assert_array_equal(m.actuator_gainprm[:, 0], robot_model(G1).kp)
    np.testing.assert_array_equal(m.actuator_biasprm, robot_model(G1).model.actuator_biasprm)
    with pytest.raises(ValueError, match="'round'"):
        robot_spec(GO2, cone="round")


@pytest.mark.parametrize("settings, message", [
    (dict(timestep=0.0, substeps=4), "timestep"), (dict(timestep=-0.01, substeps=2), "timestep"),
    (dict(timestep=0.01, substeps=0), "substeps"), (dict(timestep=0.01, substeps=2, cone="round"), "'round'"),
    (dict(timestep=0.01, substeps=2, impratio=0.5), "impratio"),
])
def test_bad_physics_settings_are_refused(settings, message):
    with pytest.raises(ValueError, match=message):
        RobotPhysics(**settings)


def test_go2_actuator_order_is_menageries_fl_fr_rl_rr():
    rm = robot_model(GO2)
    legs = [j.split("_")[0] for j in rm.actuator_joints]
    assert legs == ["FL"] * 3 + ["FR"] * 3 + ["RL"] * 3 + ["RR"] * 3
    np.testing.assert_array_equal(rm.joint_qpos, np.arange(7, 19))
    np.testing.assert_array_equal(rm.joint_qvel, np.arange(6, 18))


def test_g1_actuators_are_in_sdk_order():
    rm = robot_model(G1)
    assert rm.actuator_joints == G1.sdk_joints
    assert rm.nu == 29


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_standing_state_is_full_physics_with_the_standing_pose_and_feet_near_the_floor(robot):
    rm = robot_model(robot)
    state = rm.standing_state()
    m = rm.model
    assert state.shape == (1 + m.nq + m.nv,)
    assert state[0] == 0.0
    np.testing.assert_array_equal(state[QPOS_OFFSET:QPOS_OFFSET + 7], [0, 0, robot.standing_height, 1, 0, 0, 0])
    np.testing.assert_array_equal(state[QPOS_OFFSET + rm.joint_qpos], rm.standing_ctrl)
    np.testing.assert_array_equal(state[QPOS_OFFSET + m.nq:], 0.0)
    d = mujoco.MjData(m)
    d.qpos[:] = rm.standing_qpos
    mujoco.mj_forward(m, d)
    spheres = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE and m.geom_bodyid[g] > 0]
    lowest = min(d.geom_xpos[g, 2] - m.geom_size[g, 0] for g in spheres)
    assert 0.0 < lowest < 0.01


def test_joint_limits_are_the_admissible_targets():
    rm = robot_model(G1)
    knee = rm.actuator_joints.index("left_knee_joint")
    assert (rm.ctrl_low[knee], rm.ctrl_high[knee]) == pytest.approx((-0.087267, 2.8798))
    assert (rm.ctrl_low <= rm.standing_ctrl).all() and (rm.standing_ctrl <= rm.ctrl_high).all()


def test_shared_arrays_are_read_only():
    with pytest.raises(ValueError):
        robot_model(GO2).standing_ctrl[0] = 1.0


def test_unknown_robot_and_joint_are_named():
    with pytest.raises(ValueError, match="'h1'"):
        robot_named("h1")
    with pytest.raises(ValueError, match="'tail_joint'"):
        G1.joint_gains("tail_joint")
