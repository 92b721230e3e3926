# @package _global_
# Controlled prior interpolation (eq. 28, Fig. 3) and the reset statistic at every rho, OOD.
#   python -m torch_proxpi +experiment=interp
#   python -m torch_proxpi.report outputs/interp
# The reference plan's other reading (conf/prior/sac.yaml), into its own folder (~20x the reference's cost):
#   python -m torch_proxpi +experiment=interp prior.reference=fresh hydra.sweep.dir=outputs/interp_fresh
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
    dir: outputs/interp
  sweeper:
    params:
      task: nav2d,reach2d
      scheme: warmstart,proxpi
      prior.rho: 0.0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0
