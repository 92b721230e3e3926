# @package _global_
# Table IV of the paper, low-DoF rows: every scheme on nav2d and reach2d, with the unseen obstacle, 50 seeds.
#   python -m torch_proxpi +experiment=ood_table
#   python -m torch_proxpi.report outputs/ood_table
# Local runs go through parallel processes (joblib); a killed sweep started again skips finished runs.
defaults:
  - override /hydra/launcher: joblib
task:
  ood: true
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/ood_table
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: vanilla,warmstart,mixture,mixture_elite,blend,gpc_cem,residual_mppi,proxpi
