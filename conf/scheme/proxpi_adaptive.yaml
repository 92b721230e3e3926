# ProxPI whose proximal weight shrinks as 1 / ||U_p - U_v||^2 once the prior is far from the vanilla update
# of the same samples (torch_proxpi/schemes/adaptive.py has the rule, its reasoning and its guarantee).
_target_: torch_proxpi.schemes.AdaptiveProxPI
alpha: ${task.controller_defaults.alpha}   # the base (largest) weight: Table I value of the task
tolerance: null   # task-cost excess the prior may leave at the fixed point; null: one temperature, the run's lambda
