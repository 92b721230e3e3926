"""The warp backend's building blocks that need no kernels: the extra's error, and which model fields go per world."""
import sys

import mujoco
import numpy as np
import pytest

from torch_proxpi.tasks.fr3.model_spec import OBSTACLE, Sphere, compose_scene
from torch_proxpi.tasks.mujoco_warp import differing_fields, import_warp, per_world_model, physics_slices

CLEARANCE = 0.05


def test_the_backend_without_its_extra_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # as if not installed
    with pytest.raises(ImportError, match=r'pip install -e "\.\[warp\]"'):
        import_warp()


@pytest.fixture(scope="module")
def spheres():
    return [compose_scene(Sphere((0.4, 0.0, 0.5), 0.08), CLEARANCE).compile(),
            compose_scene(Sphere((0.3, 0.2, 0.4), 0.06), CLEARANCE).compile()]


@pytest.fixture(scope="module")
def mjw():
    return import_warp()


def test_seeds_whose_spheres_differ_get_the_spheres_fields_per_world(spheres, mjw):
    _, mujoco_warp = mjw
    assert sorted(differing_fields(spheres, mujoco_warp.Model)) == ["geom_aabb", "geom_pos", "geom_rbound", "geom_size"]
    assert differing_fields([spheres[0]] * 3, mujoco_warp.Model) == []


def test_seeds_whose_models_differ_in_structure_are_refused_by_name(spheres, mjw):
    _, mujoco_warp = mjw
    without = compose_scene(None, CLEARANCE).compile()
    with pytest.raises(ValueError, match="geom_type"):
        differing_fields([spheres[0], without], mujoco_warp.Model)
    other_step = compose_scene(Sphere((0.4, 0.0, 0.5), 0.08), CLEARANCE)
    other_step.option.timestep = 0.005
    with pytest.raises(ValueError, match="opt.timestep"):
        differing_fields([spheres[0], other_step.compile()], mujoco_warp.Model)


def test_each_world_row_holds_its_seeds_sphere(spheres, mjw):
    wp, mujoco_warp = mjw
    with wp.ScopedDevice("cpu"):
        model = per_world_model(wp, mujoco_warp, [spheres[0], spheres[1], spheres[0]])
    obstacle = spheres[0].geom(OBSTACLE).id
    rows = model.geom_pos.numpy()[:, obstacle]
    np.testing.assert_allclose(rows, [[0.4, 0.0, 0.5], [0.3, 0.2, 0.4], [0.4, 0.0, 0.5]], atol=1e-7)
    np.testing.assert_allclose(model.geom_size.numpy()[:, obstacle, 0], [0.08, 0.06, 0.08], atol=1e-7)
    assert model.geom_quat.shape[0] == 1  # what the seeds share stays one row


def test_the_physics_state_maps_onto_time_qpos_qvel_act(spheres):
    m = spheres[0]
    slices = physics_slices(m)
    assert slices["time"] == slice(0, 1) and slices["qpos"] == slice(1, 1 + m.nq)
    assert slices["qvel"] == slice(1 + m.nq, 1 + m.nq + m.nv) and slices["act"].stop == mujoco.mj_stateSize(
        m, mujoco.mjtState.mjSTATE_FULLPHYSICS)
