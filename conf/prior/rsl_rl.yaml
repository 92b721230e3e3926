# Your own locomotion prior: an rsl-rl checkpoint (model_*.pt of OnPolicyRunner, e.g. from
# python -m torch_proxpi.priors.unitree.train_rsl_rl) whose observation and action a deploy.yaml describes,
# its current joint targets held over the horizon like the Unitree RL Lab policies'.
#   python -m torch_proxpi task=go2_rear prior=rsl_rl prior.checkpoint=runs/go2/model_1500.pt prior.deploy=runs/go2/deploy.yaml
_target_: torch_proxpi.priors.unitree.load_rsl_rl_prior
checkpoint: ???            # the model_*.pt
deploy: ???                # its deploy.yaml (train_rsl_rl writes one beside the checkpoints)
command: [0.0, 0.0, 0.0]   # (vx [m/s], vy [m/s], wz [rad/s]) the policy is asked to track
activation: elu            # the actor's hidden activation (rsl-rl's default)
rho: null                  # eq. 28 interpolation: not used on these platforms
# control steps between the prior's queries; the plan is shifted in between (1: re-queried every replan; priors/requery.py)
requery_every: 1
