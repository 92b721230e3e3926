# The task's SAC prior rolled out in closed loop over the horizon (paper Sec. IV-A).
# The runner supplies the rest: instantiate(cfg.prior, task=task, horizon=cfg.controller.T).
_target_: torch_proxpi.priors.load_sac_prior
# null: the committed priors/checkpoints/<task>_sac.pt (train with python -m torch_proxpi.priors.train_sac task=<task>)
checkpoint: null
# true: load it even where the task's plant or ID world differs from the one it was trained on
allow_task_mismatch: false
# Eq. 28: U_p(rho) = (1 - rho) U_ref + rho U_sac, U_ref from a vanilla MPPI with reference_samples per replan.
rho: null
# The reference plan of eq. 28 (both readings of the paper's text, priors/interpolation.py):
# carried: a closed-loop MPPI that carries its own shifted nominal across replans (the default:
#   closer to the paper's reported Fig. 3 statistics);
# fresh: solved from the current state at every replan, from the zero nominal, carrying nothing.
reference: carried
reference_samples: 128
reference_iterations: null   # MPPI updates per replan; null: the reading's own, 1 carried, T (horizon) fresh
# control steps between the prior's queries; the plan is shifted in between (1: re-queried every replan; priors/requery.py)
requery_every: 1
