"""Conditional flow matching prior: the whole FR3 joint-position sequence U_p [T, 7] in one query."""
from torch_proxpi.priors.flow_matching.prior import FlowPrior, load_flow_prior

__all__ = ["FlowPrior", "load_flow_prior"]
