# python -m torch_proxpi.priors.train_sac task=nav2d   (or task=reach2d)
# The plant and its in-distribution world are the app's own task config (conf/task/<task>.yaml);
# the checkpoint records the task parameters it was trained on, and the app refuses it on others.
defaults:
  - task: nav2d
  - sac_training: ${task}
  - _self_

seed: 0
total_timesteps: ${sac_training.total_timesteps}
# One thread: SB3 SAC with [64,64] networks is ~5x slower with 2 threads on the 2-core machine.
torch_threads: 1
# Training episodes use seeds from here on (SEED_STRIDE apart per training seed), disjoint from evaluation seeds 0..N.
first_episode_seed: 100000
# the policy input, a method of the task: observation, or obstacle_observation (prior=sac_obstacle: the nearest
# obstacle's offset and radius too, zeros in the obstacle-free training world)
observation: observation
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
  # a task may set its own (sac_training/<task>.yaml target_entropy); auto: -action_dim
  target_entropy: ${oc.select:sac_training.target_entropy,auto}

eval:
  first_seed: 0
  seeds: 20

hydra:
  run:
    dir: outputs/train_sac/${hydra:runtime.choices.task}/${now:%Y-%m-%d_%H-%M-%S}
