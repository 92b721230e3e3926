# @package _global_
# The FR3 target switch of Fig. 4 (paper Sec. IV-E-2) on the MuJoCo twin (FR3Env, lock-step): the ACT
# prior's training target, then at 8.3 s an unseen one. ProxPI reaches and holds the new target;
# warm-start stays near the training target. Vanilla MPPI (no prior) for reference.
#   python -m torch_proxpi +experiment=target_switch
#   python -m torch_proxpi.report outputs/target_switch      (switch_fr3_switch.png: Fig. 4, and its numbers)
# One robot per run (seeds=1); seed 0 is a tuning seed, 1000 a held-out one (each its own start posture).
defaults:
  - override /hydra/launcher: joblib
  - override /prior: act
seeds: 1
show_progress: false
hydra:
  mode: MULTIRUN
  launcher:
    n_jobs: 2
  sweep:
    dir: outputs/target_switch
  sweeper:
    params:
      task: fr3_switch
      scheme: vanilla,warmstart,proxpi
      seed: 0,1000
