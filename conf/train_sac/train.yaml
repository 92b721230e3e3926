# python -m torch_proxpi.priors.train_sac task=nav2d   (or task=reach2d)
defaults:
  - task: nav2d
  - _self_

seed: 0
total_timesteps: ${task.total_timesteps}
# One thread: SB3 SAC with [64,64] networks is ~5x slower with 2 threads on the 2-core machine.
torch_threads: 1
# Training episodes use seeds from here on (SEED_STRIDE apart per training seed), disjoint from evaluation seeds 0..N.
first_episode_seed: 100000
# null: the package's priors/checkpoints/<task>_sac.pt
output: null
verbose: 0

sac:
  net_arch: [64, 64]
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  tau: 0.01
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  # a task may set its own (task/<name>.yaml target_entropy); auto: -action_dim
  target_entropy: ${oc.select:task.target_entropy,auto}

eval:
  first_seed: 0
  seeds: 20

hydra:
  run:
    dir: outputs/train_sac/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
