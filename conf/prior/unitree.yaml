# The Unitree RL Lab velocity policy of the task's robot (Go2 or G1), its current joint targets held
# over the horizon (paper Sec. IV). The runner supplies the rest: instantiate(cfg.prior, task=task, horizon=cfg.controller.T).
# A zero velocity command: the policy stands, and knows nothing of rearing or squatting.
_target_: torch_proxpi.priors.unitree.load_unitree_prior
command: [0.0, 0.0, 0.0]   # (vx [m/s], vy [m/s], wz [rad/s]) the policy is asked to track
directory: null            # null: $UNITREE_RL_LAB_ROOT/<robot folder>, else ../shared/priors/unitree_rl_lab beside the checkout
rho: null                  # eq. 28 interpolation: not used on these platforms
# control steps between the prior's queries; the plan is shifted in between (1: re-queried every replan; priors/requery.py)
requery_every: 1
