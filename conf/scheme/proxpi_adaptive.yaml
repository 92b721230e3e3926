# ProxPI whose proximal weight shrinks as 1 / ||U_p - U^-||^2 once the prior is far from the carried
# nominal (torch_proxpi/schemes/adaptive.py has the rule and its reasoning, Sec. III-D).
_target_: torch_proxpi.schemes.AdaptiveProxPI
alpha: ${task.controller_defaults.alpha}   # the base (largest) weight: Table I value of the task
tolerance: null   # task-cost excess the prior may leave at the fixed point; null: one temperature, the run's lambda
