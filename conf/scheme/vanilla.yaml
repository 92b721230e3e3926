_target_: torch_proxpi.schemes.Vanilla
