_target_: torch_proxpi.schemes.ResidualMPPI
scale: 1.0   # weight of the prior log-likelihood
