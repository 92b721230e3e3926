"""The composed FR3 scene: an obstacle compiled in place is touched and measured, the marker never collides."""
import mujoco
import numpy as np
import pytest

from torch_proxpi.tasks.fr3.model_spec import SENSORS, Sphere, compose_scene, sensor_slices
from torch_proxpi.tasks.fr3.robot import END_EFFECTOR, HOME

CLEARANCE = 0.05


def _at_home(obstacle):
    model = compose_scene(obstacle, CLEARANCE).compile()
    data = mujoco.MjData(model)
    data.qpos[:] = HOME
    mujoco.mj_forward(model, data)
    return model, data


@pytest.fixture(scope="module")
def flange():
    _, data = _at_home(None)
    return data.site(END_EFFECTOR).xpos.copy()


def test_obstacle_compiled_in_place_is_detected(flange):
    model, data = _at_home(Sphere(tuple(flange.tolist()), 0.05))
    obstacle = model.geom("obstacle").id
    contacts = data.contact[: data.ncon]
    assert (contacts.geom == obstacle).any(axis=1).any() and (contacts.dist < 0).any()
    assert data.sensordata[SENSORS["obstacle_distance"]].min() < 0


def test_distance_sensors_measure_each_link_within_the_obstacle_zone(flange):
    # a sphere under the flange: link7's collision mesh is its nearest link
    for gap, within in ((0.02, True), (0.12, False)):
        model, data = _at_home(Sphere(tuple((flange - [0, 0, 0.05 + gap]).tolist()), 0.05))
        distance = data.sensordata[SENSORS["obstacle_distance"]]
        assert len(distance) == 7
        if within:
            assert 0 < distance[-1] < CLEARANCE and distance[-1] == distance.min()
        else:
            assert np.allclose(distance, CLEARANCE)  # capped at the cutoff
        assert data.ncon == 0  # measuring is not touching


def test_sensor_names_are_where_the_cost_reads_them():
    model, _ = _at_home(Sphere((0.3, 0.4, 0.5), 0.05))
    slices = sensor_slices(model)
    assert slices["ee_pos"] == SENSORS["ee_pos"] and slices["ee_quat"] == SENSORS["ee_quat"]
    assert slices["floor_contact"] == SENSORS["floor_contact"]
    assert slices["obstacle_distance_fr3_link1"].start == SENSORS["obstacle_distance"].start


def test_target_marker_is_visual_only_and_free_space_has_no_obstacle_sensors():
    model, _ = _at_home(None)
    geoms = np.flatnonzero(model.geom_bodyid == model.body("target").id)
    assert len(geoms) > 0 and (model.geom_contype[geoms] == 0).all() and (model.geom_conaffinity[geoms] == 0).all()
    assert model.nsensordata == SENSORS["obstacle_distance"].start


def test_floor_contact_sensor_fires_when_the_arm_is_on_the_floor():
    model, data = _at_home(None)
    data.qpos[:] = [0.0, 1.7, 0.0, -0.2, 0.0, 0.6, 0.0]  # stretched forward and down into the floor
    mujoco.mj_forward(model, data)
    found, distance = data.sensordata[SENSORS["floor_contact"]]
    assert found > 0 and distance < 0
