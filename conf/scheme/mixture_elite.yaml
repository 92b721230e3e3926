_target_: torch_proxpi.schemes.MixtureElite
elite_fraction: 0.25
