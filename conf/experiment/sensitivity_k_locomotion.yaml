# @package _global_
# Sensitivity to the rollout budget K (Fig. 5a) on the Go2 rear-up and the G1 squat, OOD.
#   python -m torch_proxpi +experiment=sensitivity_k_locomotion
#   python -m torch_proxpi.report outputs/sensitivity_k_locomotion
# Local runs go through parallel processes (joblib); a killed sweep started again skips finished runs.
# One replan of these tasks costs 0.1-1 s of CPU: on a 2-core machine run few seeds (seeds=10), on a
# bigger one raise hydra.launcher.n_jobs (each job batches its seeds into one mujoco.rollout call).
defaults:
  - override /hydra/launcher: joblib
  - override /prior: unitree
task:
  ood: true
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: outputs/sensitivity_k_locomotion
  sweeper:
    params:
      task: go2_rear,g1_squat
      scheme: vanilla,warmstart,proxpi
      controller.K: 8,16,32,64,128,256
