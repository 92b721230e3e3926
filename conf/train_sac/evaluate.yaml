# python -m torch_proxpi.priors.evaluate_prior task=nav2d seeds=20
defaults:
  - task: nav2d
  - _self_

# null: the package's priors/checkpoints/<task>_sac.pt
checkpoint: null
first_seed: 0
seeds: 20
torch_threads: 1

hydra:
  run:
    dir: outputs/evaluate_prior/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
