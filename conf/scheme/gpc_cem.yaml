_target_: torch_proxpi.schemes.GPCCEM
elite_fraction: 0.1
smoothing: 0.5
min_std_fraction: 0.5   # floor of the CEM spread, x sigma: lower and the nominal half stops exploring
