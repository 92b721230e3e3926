"""Locomotion policies as priors for the Go2 and G1 tasks: Unitree RL Lab exports (ONNX + deploy.yaml), rsl-rl checkpoints."""
from torch_proxpi.priors.unitree.deploy import DeployConfig, ObservationTerm, read_deploy
from torch_proxpi.priors.unitree.observation import ObservationBuilder, projected_gravity
from torch_proxpi.priors.unitree.onnx_policy import OnnxMLP, load_onnx_mlp
from torch_proxpi.priors.unitree.policy_files import policy_dir, policy_root
from torch_proxpi.priors.unitree.prior import LocomotionPrior, load_unitree_prior, locomotion_prior
from torch_proxpi.priors.unitree.rsl_rl_policy import RslRlActor, load_rsl_rl_actor, load_rsl_rl_prior, rsl_rl_prior

__all__ = [
    "DeployConfig",
    "LocomotionPrior",
    "ObservationBuilder",
    "ObservationTerm",
    "OnnxMLP",
    "RslRlActor",
    "load_onnx_mlp",
    "load_rsl_rl_actor",
    "load_rsl_rl_prior",
    "load_unitree_prior",
    "locomotion_prior",
    "policy_dir",
    "policy_root",
    "projected_gravity",
    "read_deploy",
    "rsl_rl_prior",
]
