"""The prior-injection schemes of Table II, and a name -> class map for configs."""
from torch_proxpi.schemes.adaptive import AdaptiveProxPI
from torch_proxpi.schemes.base import Scheme, Update
from torch_proxpi.schemes.cem import GPCCEM
from torch_proxpi.schemes.centred import Blend, ProxPI, Vanilla, WarmStart
from torch_proxpi.schemes.mixture import Mixture, MixtureElite
from torch_proxpi.schemes.residual import ResidualMPPI

SCHEMES = {
    "vanilla": Vanilla,
    "warmstart": WarmStart,
    "mixture": Mixture,
    "mixture_elite": MixtureElite,
    "blend": Blend,
    "gpc_cem": GPCCEM,
    "residual_mppi": ResidualMPPI,
    "proxpi": ProxPI,
    "proxpi_adaptive": AdaptiveProxPI,
}

__all__ = ["Scheme", "Update", "SCHEMES", *[cls.__name__ for cls in SCHEMES.values()]]
