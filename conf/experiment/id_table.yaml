# @package _global_
# Table III of the paper, low-DoF rows: every scheme on nav2d and reach2d, in the training world, 50 seeds.
#   python -m torch_proxpi +experiment=id_table
#   python -m torch_proxpi.report outputs/id_table
# Local runs go through parallel processes (joblib); a killed sweep started again skips finished runs.
defaults:
  - override /hydra/launcher: joblib
task:
  ood: false
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/id_table
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: vanilla,warmstart,mixture,mixture_elite,blend,gpc_cem,residual_mppi,proxpi
