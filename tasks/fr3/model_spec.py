"""The FR3 MuJoCo model composed in code (an MjSpec; the episode's command is PoseScene in task.py): Menagerie's FR3 on
its floor, a target marker, and in OOD a sphere.

MuJoCo precomputes the bounding volumes of static world geoms at compile time, so an obstacle moved
after compiling would keep its old box and detect no contacts: every seed's model is compiled with its
obstacle in place (the generic MuJoCo task compiles one model per distinct obstacle). The target
marker is a visual-only mocap body, so one compiled model serves every target.

Sensors, in this order (the planning cost reads them at each control-step boundary of a rollout):

* ``ee_pos`` [3], ``ee_quat`` [4]: pose of the end-effector site;
* ``floor_contact`` [2]: (found, distance) of the arm's deepest contact with the floor;
* ``obstacle_distance`` [7] (OOD only): signed distance of each link's collision mesh to the sphere,
  capped at ``obstacle_zone`` (a geom-to-geom distance sensor: cheap, where a body-level one would also
  measure every visual mesh).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from torch_proxpi.tasks.fr3.robot import END_EFFECTOR, LINKS, fr3_spec

TARGET = "target"
OBSTACLE = "obstacle"  # the generic plant counts contacts with geoms named so as collisions
FLOOR = "floor"  # Menagerie's scene.xml names its ground plane so
SENSORS = {"ee_pos": slice(0, 3), "ee_quat": slice(3, 7), "floor_contact": slice(7, 9), "obstacle_distance": slice(9, 16)}
# contact sensor: report (found, dist) of the single contact of least distance
_CONTACT_DATA_FOUND_DIST = 1 | 8
_CONTACT_REDUCE_MINDIST = 1


@dataclass(frozen=True)
class Sphere:
    """A spherical obstacle: centre (x, y, z) in the world [m] and radius [m]."""

    centre: tuple[float, float, float]
    radius: float

    def __post_init__(self):
        if len(self.centre) != 3 or not self.radius > 0:
            raise ValueError(f"Sphere: expected a centre (x, y, z) and a radius > 0, got {self.centre} and {self.radius}")


def compose_scene(obstacle: Sphere | None, obstacle_zone: float) -> mujoco.MjSpec:
    """FR3 + floor + target marker (+ obstacle) with the sensors above, at Menagerie's timestep."""
    spec = fr3_spec("scene")
    _add_target_marker(spec)
    spec.add_sensor(name="ee_pos", type=mujoco.mjtSensor.mjSENS_FRAMEPOS, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=END_EFFECTOR)
    spec.add_sensor(name="ee_quat", type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=END_EFFECTOR)
    # objtype XBODY is "subtree1": every link from fr3_link1 on
    spec.add_sensor(name="floor_contact", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_XBODY,
                    objname=LINKS[0], reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=FLOOR,
                    intprm=[_CONTACT_DATA_FOUND_DIST, _CONTACT_REDUCE_MINDIST, 1])
    if obstacle is not None:
        spec.worldbody.add_geom(name=OBSTACLE, type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=list(obstacle.centre),
                                size=[obstacle.radius, 0, 0], rgba=[0.85, 0.3, 0.25, 1.0])
        for link in LINKS:
            spec.add_sensor(name=f"obstacle_distance_{link}", type=mujoco.mjtSensor.mjSENS_GEOMDIST,
                            objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=f"{link}_collision",
                            reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=OBSTACLE, cutoff=obstacle_zone)
    return spec


def _add_target_marker(spec: mujoco.MjSpec) -> None:
    """A small triad (x red, y green, z blue) that never collides."""
    marker = spec.worldbody.add_body(name=TARGET, mocap=True)
    visual = dict(contype=0, conaffinity=0, group=1)
    marker.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.015, 0, 0], rgba=[1, 0.8, 0.1, 0.9], **visual)
    for axis, rgba in zip(np.eye(3), ([1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1])):
        marker.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, *(0.06 * axis)], size=[0.004, 0, 0],
                        rgba=rgba, **visual)


def sensor_slices(model: mujoco.MjModel) -> dict[str, slice]:
    """{sensor name: its slice of ``sensordata``}."""
    out = {}
    for i in range(model.nsensor):
        s = model.sensor(i)
        out[s.name] = slice(int(s.adr[0]), int(s.adr[0] + s.dim[0]))
    return out


def robot_geoms(model: mujoco.MjModel) -> np.ndarray:
    """[ngeom] bool: the geom belongs to a moving arm link."""
    link_ids = {model.body(name).id for name in LINKS}
    return np.isin(model.geom_bodyid, list(link_ids))
