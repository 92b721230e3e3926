# @package _global_
# Optuna search over ProxPI's alpha and the temperature lambda, maximising mean OOD progress on
# seeds 0-49; the best values are then run once on the held-out seeds 1000-1049.
#   python -m torch_proxpi +experiment=tune task=reach2d
# The objective is the mean progress the app returns; the study's best values are in
# outputs/tune/optimization_results.yaml, their held-out scores in outputs/tune/heldout_results.yaml
# (the run itself in outputs/tune/heldout/).
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe
  - override /scheme: proxpi
task:
  ood: true
seed: 0
seeds: 50
show_progress: false
hydra:
  mode: MULTIRUN
  callbacks:
    heldout:
      _target_: torch_proxpi.app.heldout.HeldOutConfirmation
      seed: 1000   # the first held-out seed: it runs as many seeds as the study tuned on
  sweep:
    dir: outputs/tune
  sweeper:
    direction: maximize
    study_name: proxpi_alpha_lambda
    n_trials: 30
    n_jobs: 1
    sampler:
      seed: 0
    params:
      scheme.alpha: tag(log, interval(0.01, 100.0))
      controller.lam: tag(log, interval(0.01, 10.0))
