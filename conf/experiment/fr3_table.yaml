# @package _global_
# Tables III and IV of the paper, FR3 obstacle rows: every scheme with the flow-matching prior, in the
# training world and with the sphere across the reach (Residual-MPPI left out, as in the README's table).
#   python -m torch_proxpi +experiment=fr3_table
#   python -m torch_proxpi.report outputs/fr3_table
# One replan costs ~20 ms on 2 cores; a 50-seed run of one scheme takes 10-15 min here.
defaults:
  - override /hydra/launcher: joblib
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/fr3_table
  sweeper:
    params:
      task: fr3_obstacle
      task.ood: true,false
      scheme: vanilla,warmstart,mixture,mixture_elite,blend,gpc_cem,proxpi
