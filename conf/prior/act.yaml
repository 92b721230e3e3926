# LeRobot's ACT behaviour-cloning prior of the FR3 target switch (paper Sec. IV-E-2 and appendix): trained
# for one flange target, it takes no target input; U_p is the first T of its 40-step joint-target chunk.
# Needs the act extra (pip install -c constraints.txt -e ".[act]"). The runner supplies the rest:
# instantiate(cfg.prior, task=task, horizon=cfg.controller.T) with T <= 40 and the task's control_dt = 0.02 s.
_target_: torch_proxpi.priors.act.prior.load_act_prior
# null: the committed priors/checkpoints/fr3_act (its training.json holds the command that made it)
checkpoint: null
# control steps between the prior's queries; the plan is shifted in between (1: re-queried every replan; priors/requery.py)
requery_every: 1
