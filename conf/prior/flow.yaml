# The FR3 flow-matching prior: the whole joint-position plan U_p [T, 7] in one query, from the joint
# state and the commanded pose, 10 Euler steps (paper Sec. IV-A).
# The runner supplies the rest: instantiate(cfg.prior, task=task, horizon=cfg.controller.T).
_target_: torch_proxpi.priors.flow_matching.load_flow_prior
# null: the committed priors/checkpoints/fr3_flow.pt (python -m torch_proxpi.priors.flow_matching.demos,
# then python -m torch_proxpi.priors.flow_matching.train); a bare file name: another checkpoint there
checkpoint: null
# true: load it even where the task's plant or ID world differs from the one it was trained on
allow_task_mismatch: false
# Eq. 28 (prior.rho): U_p(rho) = (1 - rho) U_ref + rho U_flow, U_ref from a vanilla MPPI with reference_samples.
rho: null
reference_samples: 128
# control steps between the prior's queries; the plan is shifted in between (1: re-queried every replan; priors/requery.py)
requery_every: 1
