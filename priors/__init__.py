"""Learned priors: observations -> prior control sequences U_p [B, T, nu]."""
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.sac_checkpoint import load_actor, sac_checkpoint_path, save_actor
from torch_proxpi.priors.sac_prior import load_sac_prior
from torch_proxpi.priors.tanh_gaussian_actor import TanhGaussianActor

__all__ = [
    "ClosedLoopPolicyPrior",
    "TanhGaussianActor",
    "load_actor",
    "load_sac_prior",
    "sac_checkpoint_path",
    "save_actor",
]
