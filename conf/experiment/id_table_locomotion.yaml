# @package _global_
# Table III of the paper, behaviour-mismatch rows: every applicable scheme on the Go2 and G1 commanded to stand (the prior's own behaviour), 50 seeds.
#   python -m torch_proxpi +experiment=id_table_locomotion
#   python -m torch_proxpi.report outputs/id_table_locomotion
# Local runs go through parallel processes (joblib); a killed sweep started again skips finished runs.
# One replan of these tasks costs 0.1-1 s of CPU: on a 2-core machine run few seeds (seeds=10), on a
# bigger one raise hydra.launcher.n_jobs (each job batches its seeds into one mujoco.rollout call).
defaults:
  - override /hydra/launcher: joblib
  - override /prior: unitree
task:
  ood: false
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/id_table_locomotion
  sweeper:
    params:
      task: go2_rear,g1_squat
      scheme: vanilla,warmstart,mixture,mixture_elite,blend,gpc_cem,proxpi
