# @package _global_
# The paper's headline in about a minute: 2D navigation with the unseen obstacle, under the
# obstacle-unaware SAC prior. Warm-start re-centres on the prior and collides; ProxPI keeps its own
# nominal, takes the prior only as a cost, and detours like vanilla MPPI.
#   python -m torch_proxpi +experiment=headline     (make run: then the report)
#   python -m torch_proxpi.report outputs/headline
defaults:
  - override /hydra/launcher: joblib
task:
  ood: true
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/headline
  sweeper:
    params:
      task: nav2d
      scheme: vanilla,warmstart,proxpi
