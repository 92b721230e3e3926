_target_: torch_proxpi.schemes.Blend
blend: 0.5   # l in l * U + (1 - l) * U_p
