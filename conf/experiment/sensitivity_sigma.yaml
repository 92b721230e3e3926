# @package _global_
# Sensitivity to the sampling noise sigma / sigma_0 (Fig. 5b), OOD.
#   python -m torch_proxpi +experiment=sensitivity_sigma
#   python -m torch_proxpi.report outputs/sensitivity_sigma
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
    dir: outputs/sensitivity_sigma
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: vanilla,warmstart,proxpi
      controller.sigma_scale: 0.25,0.5,1.0,2.0,4.0
