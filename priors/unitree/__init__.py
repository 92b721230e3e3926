"""Unitree RL Lab locomotion policies (ONNX + deploy.yaml) as priors for the Go2 and G1 tasks."""
from torch_proxpi.priors.unitree.deploy import DeployConfig, ObservationTerm, read_deploy
from torch_proxpi.priors.unitree.observation import ObservationBuilder, projected_gravity
from torch_proxpi.priors.unitree.onnx_policy import OnnxMLP, load_onnx_mlp
from torch_proxpi.priors.unitree.policy_files import policy_dir, policy_root
from torch_proxpi.priors.unitree.prior import LocomotionPrior, load_unitree_prior, locomotion_prior

__all__ = [
    "DeployConfig",
    "LocomotionPrior",
    "ObservationBuilder",
    "ObservationTerm",
    "OnnxMLP",
    "load_onnx_mlp",
    "load_unitree_prior",
    "locomotion_prior",
    "policy_dir",
    "policy_root",
    "projected_gravity",
    "read_deploy",
]
