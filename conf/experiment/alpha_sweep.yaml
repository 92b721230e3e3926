# @package _global_
# ProxPI's proximal weight alpha on a log grid (Fig. 6), OOD: where it collapses onto the prior.
#   python -m torch_proxpi +experiment=alpha_sweep
#   python -m torch_proxpi.report outputs/alpha_sweep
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
    dir: outputs/alpha_sweep
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: proxpi
      scheme.alpha: 0.01,0.03,0.1,0.3,1.0,3.0,10.0,30.0,100.0,300.0
