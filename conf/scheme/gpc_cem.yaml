_target_: torch_proxpi.schemes.GPCCEM
elite_fraction: 0.1      # elites refit the CEM spread (hydrax examples: 3-20 of 32-1024)
min_std_fraction: 1.0    # spread floor x sigma: sigma_min = sigma_start, as in hydrax v0.0.1's CEM examples (the version gpc pins)
max_std_fraction: null   # spread cap x sigma; null: none, as in hydrax (judo clips at its sigma_max)
