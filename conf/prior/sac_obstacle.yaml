# The fine-tuning experiment's own SAC prior (nav2d): its input is the task's obstacle_observation, the goal and
# velocity as prior=sac plus the nearest obstacle's body-frame offset and radius (zeros in distribution, where it
# was trained exactly like prior=sac), so a detour learned by fine-tuning can generalise to obstacles elsewhere:
#   python -m torch_proxpi +experiment=finetune task=nav2d prior=sac_obstacle
# Its checkpoint: priors/checkpoints/nav2d_sac_obstacle.pt, trained with
#   python -m torch_proxpi.priors.train_sac task=nav2d observation=obstacle_observation \
#       output=priors/checkpoints/nav2d_sac_obstacle.pt
_target_: torch_proxpi.priors.load_sac_prior
observation: obstacle_observation
checkpoint: null
allow_task_mismatch: false
rho: null
requery_every: 1     # finetune differentiates through a prior queried at every replan
