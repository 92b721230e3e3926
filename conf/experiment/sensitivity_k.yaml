# @package _global_
# Sensitivity to the rollout budget K (Fig. 5a), OOD.
#   python -m torch_proxpi +experiment=sensitivity_k
#   python -m torch_proxpi.report outputs/sensitivity_k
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
    dir: outputs/sensitivity_k
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: vanilla,warmstart,proxpi
      controller.K: 8,16,32,64,128,256
