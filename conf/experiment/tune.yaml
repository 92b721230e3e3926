# @package _global_
# Optuna search over ProxPI's alpha and the temperature lambda, maximising mean OOD progress.
#   python -m torch_proxpi +experiment=tune task=reach2d
# The objective is the mean progress the app returns; the study's best values are in
# outputs/tune/optimization_results.yaml.
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe
  - override /scheme: proxpi
task:
  ood: true
seeds: 20
show_progress: false
hydra:
  mode: MULTIRUN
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
