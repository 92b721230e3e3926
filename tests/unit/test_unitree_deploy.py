"""deploy.yaml read exactly, the joint maps by name, and clear errors for files that do not fit the model."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from torch_proxpi.priors.unitree.deploy import read_deploy
from torch_proxpi.priors.unitree.policy_files import policy_dir
from torch_proxpi.priors.unitree.prior import check_plant_matches_training, policy_to_actuator
from torch_proxpi.tasks.unitree import G1, GO2, PLANNING_PHYSICS, RobotPhysics, robot_model

ROBOTS = (GO2, G1)


def deploy_path(robot) -> Path:
    return policy_dir(robot.policy_folder) / "deploy.yaml"


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_robot_gains_and_standing_pose_are_the_deploy_files(robot):
    deploy = read_deploy(deploy_path(robot))
    for joint, (kp, kd) in deploy.joint_gains(robot.sdk_joints).items():
        assert robot.joint_gains(joint) == (kp, kd), joint
    for joint, angle in zip(deploy.policy_joints(robot.sdk_joints), deploy.default_joint_pos):
        assert robot.standing_angle(joint) == angle, joint
    np.testing.assert_array_equal(deploy.action_offset, deploy.default_joint_pos)
    np.testing.assert_array_equal(deploy.action_scale, 0.25)
    assert deploy.step_dt == 0.02
    assert deploy.command_ranges.shape == (3, 2)


def test_go2_observation_layout():
    deploy = read_deploy(deploy_path(GO2))
    layout = [(t.name, t.size, t.history) for t in deploy.observations]
    assert layout == [("base_ang_vel", 3, 1), ("projected_gravity", 3, 1), ("keyboard_velocity_commands", 3, 1),
                      ("joint_pos_rel", 12, 1), ("joint_vel_rel", 12, 1), ("last_action", 12, 1)]
    assert deploy.observation_size == 45
    np.testing.assert_array_equal(deploy.command_ranges, [[-1.0, 1.0], [-0.4, 0.4], [-1.0, 1.0]])
    np.testing.assert_array_equal(deploy.observations[0].scale, 0.2)
    np.testing.assert_array_equal(deploy.observations[4].scale, 0.05)
    assert deploy.observations[3].clip == (-100.0, 100.0)
    assert deploy.action_clip.shape == (12, 2)


def test_g1_observation_layout_and_the_python_slice_tag():
    deploy = read_deploy(deploy_path(G1))  # its actions.joint_ids is a !!python/object/apply:builtins.slice
    assert [t.name for t in deploy.observations] == [
        "base_ang_vel", "projected_gravity", "velocity_commands", "joint_pos_rel", "joint_vel_rel", "last_action"]
    assert all(t.history == 5 and t.clip is None for t in deploy.observations)
    assert deploy.observation_size == 480 == 5 * (3 + 3 + 3 + 3 * 29)
    assert deploy.action_clip is None


def test_go2_policy_joints_map_to_menagerie_actuators_by_name():
    deploy = read_deploy(deploy_path(GO2))
    names = deploy.policy_joints(GO2.sdk_joints)
    assert names[:4] == ("FL_hip_joint", "FR_hip_joint", "RL_hip_joint", "RR_hip_joint")
    assert names[8:] == ("FL_calf_joint", "FR_calf_joint", "RL_calf_joint", "RR_calf_joint")
    # Menagerie's actuators are FL, FR, RL, RR x (hip, thigh, calf); the map as MJCF indices would be wrong.
    mapping = policy_to_actuator(deploy, robot_model(GO2))
    np.testing.assert_array_equal(mapping, [0, 3, 6, 9, 1, 4, 7, 10, 2, 5, 8, 11])
    assert not np.array_equal(mapping, deploy.joint_ids_map)


def test_g1_policy_joints_map_to_mjcf_indices():
    deploy = read_deploy(deploy_path(G1))
    np.testing.assert_array_equal(policy_to_actuator(deploy, robot_model(G1)), deploy.joint_ids_map)


def edited(robot, tmp_path: Path, edit) -> Path:
    raw = yaml.unsafe_load(deploy_path(robot).read_text())
    edit(raw)
    path = tmp_path / "deploy.yaml"
    path.write_text(yaml.dump(raw))
    return path


@pytest.mark.parametrize("edit, message", [
    (lambda r: r.update(stiffness=r["stiffness"][:-1]), r"stiffness .*expected shape \[12\], got \[11\]"),
    (lambda r: r.update(joint_ids_map=[0] * 12), "permutation"),
    (lambda r: r["observations"].update(base_lin_vel={"scale": [1, 1, 1]}), "unknown observation term 'base_lin_vel'"),
    (lambda r: r.pop("step_dt"), "missing key 'step_dt'"),
    (lambda r: r["observations"]["joint_vel_rel"].update(scale=[0.05] * 11), r"joint_vel_rel.scale: expected shape \[12\]"),
    (lambda r: r["actions"]["JointPositionAction"].update(offset=[0.0] * 13), r"offset .*got \[13\]"),
])
def test_malformed_deploy_files_are_named(tmp_path, edit, message):
    with pytest.raises(ValueError, match=message):
        read_deploy(edited(GO2, tmp_path, edit))


def test_deploy_of_another_size_than_the_model_is_refused(tmp_path):
    def drop_a_joint(raw):
        raw["joint_ids_map"] = list(range(11))
        for key in ("stiffness", "damping", "default_joint_pos"):
            raw[key] = raw[key][:11]
        action = raw["actions"]["JointPositionAction"]
        for key in ("scale", "offset", "clip"):
            action[key] = action[key][:11]
        for term in ("joint_pos_rel", "joint_vel_rel", "last_action"):
            raw["observations"][term]["scale"] = raw["observations"][term]["scale"][:11]

    deploy = read_deploy(edited(GO2, tmp_path, drop_a_joint))
    with pytest.raises(ValueError, match="11 policy joints, the go2 model has 12 actuators"):
        policy_to_actuator(deploy, robot_model(GO2))


def test_deploy_of_another_robot_is_refused():
    with pytest.raises(ValueError, match="29 policy joints, the go2 model has 12"):
        policy_to_actuator(read_deploy(deploy_path(G1)), robot_model(GO2))


def test_deploy_whose_joints_the_model_lacks_is_refused():
    deploy = read_deploy(deploy_path(GO2))
    renamed = replace(GO2, sdk_joints=tuple(j.replace("FR_", "XR_") for j in GO2.sdk_joints))
    with pytest.raises(ValueError, match=r"joints \['XR_hip_joint'.*have no actuator"):
        policy_to_actuator(deploy, replace(robot_model(GO2), robot=renamed))


def test_gains_other_than_trained_are_refused(tmp_path):
    deploy = read_deploy(edited(GO2, tmp_path, lambda r: r.update(stiffness=[30.0] + r["stiffness"][1:])))
    # stiffness[0] is SDK motor 0, the FR hip
    with pytest.raises(ValueError, match="'FR_hip_joint' was trained with kp=30.0, kd=0.5; the model has kp=25.0"):
        check_plant_matches_training(deploy, robot_model(GO2))


def test_control_period_other_than_the_policy_step_is_refused():
    deploy = read_deploy(deploy_path(GO2))
    check_plant_matches_training(deploy, robot_model(GO2, PLANNING_PHYSICS))
    with pytest.raises(ValueError, match="every 0.02 s, the model's control period is 0.01"):
        check_plant_matches_training(deploy, robot_model(GO2, RobotPhysics(0.005, 2)))


def test_missing_policy_folder_names_the_variable(tmp_path, monkeypatch):
    monkeypatch.setenv("UNITREE_RL_LAB_ROOT", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="UNITREE_RL_LAB_ROOT"):
        policy_dir(GO2.policy_folder)
