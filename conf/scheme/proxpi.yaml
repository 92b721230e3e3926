_target_: torch_proxpi.schemes.ProxPI
alpha: ${task.controller_defaults.alpha}   # Table I value of the task
