# @package _global_
# Rollout budget across every scheme (Fig. 7), OOD.
#   python -m torch_proxpi +experiment=budget
#   python -m torch_proxpi.report outputs/budget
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
    dir: outputs/budget
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: vanilla,warmstart,mixture,mixture_elite,blend,gpc_cem,residual_mppi,proxpi
      controller.K: 8,16,32,64,128,256
