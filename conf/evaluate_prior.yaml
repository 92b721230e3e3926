# python -m torch_proxpi.priors.evaluate_prior task=nav2d seeds=20
defaults:
  - task: nav2d
  - _self_

# The same task config as the app (conf/task/<task>.yaml).
# null: the package's priors/checkpoints/<task>_sac.pt
checkpoint: null
first_seed: 0
seeds: 20
torch_threads: 1
# true: score a checkpoint on task parameters other than those it was trained on
allow_task_mismatch: false

hydra:
  run:
    dir: outputs/evaluate_prior/${hydra:runtime.choices.task}/${now:%Y-%m-%d_%H-%M-%S}
