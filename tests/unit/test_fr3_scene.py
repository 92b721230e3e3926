"""The composed FR3 scene: an obstacle compiled in place is touched, the sensors report it, the marker never collides."""
import mujoco
import numpy as np
import pytest

from torch_proxpi.tasks.fr3.plant import FR3Plant
from torch_proxpi.tasks.fr3.robot import END_EFFECTOR, HOME
from torch_proxpi.tasks.fr3.scene import Sphere, compile_scene, scene_models, sensor_slices


def _home_end_effector() -> np.ndarray:
    model = compile_scene(None)
    data = mujoco.MjData(model)
    data.qpos[:] = HOME
    mujoco.mj_kinematics(model, data)
    return data.site(END_EFFECTOR).xpos.copy()


@pytest.fixture(scope="module")
def flange():
    return _home_end_effector()


def test_each_seed_model_has_its_own_obstacle_and_detects_contact_with_it(flange):
    near, far = Sphere(tuple(flange.tolist()), 0.05), Sphere((0.0, 0.6, 0.3), 0.05)
    models = scene_models([near, far, None, None])
    assert models[2] is models[3]  # seeds without an obstacle share one model
    plant = FR3Plant(models[:3], np.stack([HOME] * 3), np.stack([flange] * 3),
                     np.tile([1.0, 0, 0, 0], (3, 1)), control_dt=0.02)
    plant.reset()
    assert plant.collided.tolist() == [True, False, False]


def test_obstacle_sensor_reports_distance_within_the_clearance_zone(flange):
    for offset, found in ((0.02, True), (0.04, True), (0.07, False)):
        # sphere below the flange: the link7 geometry is about 1 cm above the site at HOME
        model = compile_scene(Sphere(tuple((flange - [0, 0, 0.05 + offset]).tolist()), 0.05), clearance=0.05)
        data = mujoco.MjData(model)
        data.qpos[:] = HOME
        mujoco.mj_forward(model, data)
        reading = data.sensordata[sensor_slices(model)["obstacle_contact"]]
        assert bool(reading[0]) == found
        if found:
            assert 0 < reading[1] < 0.05
        # a contact in the gap zone enters no constraint, so it pushes nothing
        contacts = data.contact[: data.ncon]
        assert (contacts.exclude == 1).all() and (contacts.efc_address == -1).all()


def test_target_marker_is_visual_only_and_free_space_model_has_no_obstacle_sensor():
    model = compile_scene(None)
    marker = model.body("target").id
    geoms = np.flatnonzero(model.geom_bodyid == marker)
    assert len(geoms) > 0 and (model.geom_contype[geoms] == 0).all() and (model.geom_conaffinity[geoms] == 0).all()
    assert set(sensor_slices(model)) == {"floor_contact", "ee_pos", "ee_quat"}


def test_planning_timestep_is_set_without_touching_the_plants():
    assert compile_scene(None, timestep=0.01).opt.timestep == 0.01
    assert compile_scene(None).opt.timestep == 0.002  # Menagerie's


def test_plant_tracks_position_targets(flange):
    plant = FR3Plant(scene_models([None]), HOME[None], flange[None], np.array([[1.0, 0, 0, 0]]), control_dt=0.02)
    plant.reset()
    target = HOME + np.array([0.3, -0.2, 0.2, 0.3, -0.2, 0.2, 0.3])
    for _ in range(50):  # 1 s
        plant.step(target[None])
    q, dq = plant.joint_state()
    assert np.abs(q[0] - target).max() < 0.02 and np.abs(dq).max() < 0.05
