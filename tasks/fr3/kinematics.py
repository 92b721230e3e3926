"""pytorch-kinematics for the FR3, built from the same MjSpec as the MuJoCo model.

pytorch-kinematics 0.10 with mujoco 4 needs two work-arounds, both here and nowhere else:

* ``build_chain_from_mjcf`` looks joint types up in ``JOINT_TYPE_MAP``, keyed by ``mujoco.mjtJoint``
  members, with the ``np.int32`` that mujoco 4's ``joint.type[0]`` returns, and raises
  ``KeyError: np.int32(3)``. The map is swapped for a plain-int-keyed copy for the duration of the build.
* It compiles the MJCF text it is given with ``MjModel.from_xml_string``, where a mesh file resolves
  only through ``assets``: the XML is written with an empty mesh directory and every mesh file is
  passed in ``assets`` under its own name.
"""
from __future__ import annotations

from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

import mujoco
import pytorch_kinematics as pk
import pytorch_kinematics.mjcf as pk_mjcf
import torch
from pytorch_kinematics.transforms import rotation_conversions
from torch import Tensor

from torch_proxpi.tasks.fr3.robot import END_EFFECTOR, JOINTS, fr3_spec


@contextmanager
def _int_keyed_joint_types():
    original = pk_mjcf.JOINT_TYPE_MAP
    # Only int keys: merged into the original, an int equal to a member would keep the member's key.
    pk_mjcf.JOINT_TYPE_MAP = {int(kind): name for kind, name in original.items()}
    try:
        yield
    finally:
        pk_mjcf.JOINT_TYPE_MAP = original


def mjcf_with_assets(spec: mujoco.MjSpec) -> tuple[str, dict[str, bytes]]:
    """(MJCF text, {mesh file: bytes}) that ``MjModel.from_xml_string(text, assets=...)`` compiles anywhere."""
    mesh_dir = Path(spec.meshdir)
    assets = {mesh.file: (mesh_dir / mesh.file).read_bytes() for mesh in spec.meshes}
    portable = spec.copy()
    portable.meshdir = ""
    portable.assets = assets  # to_xml compiles the spec first
    return portable.to_xml(), assets


def fr3_chain(dtype: torch.dtype | None = None, device: torch.device | str = "cpu") -> pk.SerialChain:
    """The FR3 from its base to the end-effector site, joints in the order of :data:`JOINTS`.

    Built once per process, dtype and device (compiling the meshes takes seconds); treat it as read-only.
    """
    return _chain(dtype or torch.get_default_dtype(), str(device))


@lru_cache(maxsize=None)
def _chain(dtype: torch.dtype, device: str) -> pk.SerialChain:
    xml, assets = mjcf_with_assets(fr3_spec("fr3"))
    with _int_keyed_joint_types():
        chain = pk.build_chain_from_mjcf(xml, assets=assets)
    serial = pk.SerialChain(chain, END_EFFECTOR)
    names = tuple(serial.get_joint_parameter_names())
    if names != JOINTS:
        raise RuntimeError(f"FR3 chain: expected joints {JOINTS}, got {names}")
    return serial.to(dtype=dtype, device=device)


def end_effector_pose(chain: pk.SerialChain, q: Tensor) -> tuple[Tensor, Tensor]:
    """q [..., 7] -> (position [..., 3], rotation matrix [..., 3, 3]) of the end-effector site."""
    matrix = _serial_product(chain)(q.reshape(-1, q.shape[-1]))
    return matrix[:, :3, 3].reshape(*q.shape[:-1], 3), matrix[:, :3, :3].reshape(*q.shape[:-1], 3, 3)


class SerialProduct:
    """A serial chain's end-frame transform as one product A_0 R_0(q_0) A_1 ... R_6(q_6) A_7 [B, 4, 4].

    The fixed transforms A_k between consecutive joint frames come from pytorch-kinematics' own forward
    kinematics at q = 0, and R_k rotates about joint k's axis in its frame. pk's general tree traversal
    costs about 450 tensor ops per call; this costs about 20, which at one problem per replan is most of
    the FR3 flow prior's time outside MuJoCo.
    """

    def __init__(self, chain: pk.SerialChain):
        frames = [chain.find_frame(name) for name in chain.get_frame_names(exclude_fixed=False)]
        joints = [f for f in frames if f.joint.joint_type != "fixed"]
        if any(f.joint.joint_type != "revolute" for f in joints):
            raise ValueError(f"SerialProduct: expected revolute joints only, got "
                             f"{[f.joint.joint_type for f in joints]}")
        zero = torch.zeros(1, chain.n_joints, dtype=chain.dtype, device=chain.device)
        at_zero = chain.forward_kinematics(zero, end_only=False)
        poses = [at_zero[f.name].get_matrix()[0] for f in joints] + [at_zero[frames[-1].name].get_matrix()[0]]
        eye = torch.eye(4, dtype=chain.dtype, device=chain.device)
        before = [eye] + poses[:-1]
        # A_k = T_{k-1}(0)^-1 T_k(0): world -> joint 1, joint k -> joint k + 1, joint 7 -> end frame
        self.fixed = torch.stack([torch.linalg.solve(b, p) for b, p in zip(before, poses)])  # [8, 4, 4]
        axes = torch.stack([f.joint.axis.to(chain.dtype) for f in joints])  # [7, 3], unit
        # Rodrigues: R = I + sin(q) K + (1 - cos(q)) K^2 with K the axis' cross-product matrix
        zeros = torch.zeros_like(axes[:, 0])
        x, y, z = axes.unbind(-1)
        K = torch.stack((zeros, -z, y, z, zeros, -x, -y, x, zeros), dim=-1).view(-1, 3, 3)
        self.cross, self.cross_squared = K, K @ K
        self.identity = torch.eye(3, dtype=chain.dtype, device=chain.device)

    def __call__(self, q: Tensor) -> Tensor:
        sin, cos = torch.sin(q)[..., None, None], torch.cos(q)[..., None, None]
        rotation = self.identity + sin * self.cross + (1 - cos) * self.cross_squared
        joint = torch.zeros(*q.shape, 4, 4, dtype=q.dtype, device=q.device)
        joint[..., :3, :3] = rotation
        joint[..., 3, 3] = 1.0
        local = self.fixed[:-1] @ joint  # [B, 7, 4, 4]: A_k R_k(q_k)
        transform = local[:, 0]
        for k in range(1, local.shape[1]):
            transform = transform @ local[:, k]
        return transform @ self.fixed[-1]


@lru_cache(maxsize=None)
def _serial_product(chain: pk.SerialChain) -> SerialProduct:
    return SerialProduct(chain)


def rotation_matrix(quat: Tensor) -> Tensor:
    """Unit quaternions (w, x, y, z) [..., 4] -> rotation matrices [..., 3, 3] (MuJoCo's convention)."""
    return pk.quaternion_to_matrix(quat)


def quaternion(matrix: Tensor) -> Tensor:
    """Rotation matrices [..., 3, 3] -> unit quaternions (w, x, y, z) [..., 4] with w >= 0."""
    q = pk.matrix_to_quaternion(matrix)
    return torch.where(q[..., :1] < 0, -q, q)


def rotation_vector(matrix: Tensor) -> Tensor:
    """Rotation matrices [..., 3, 3] -> axis * angle [..., 3], angle in [0, pi]."""
    return rotation_conversions.matrix_to_axis_angle(matrix)
