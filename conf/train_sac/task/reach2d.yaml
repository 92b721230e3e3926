name: reach2d
env:
  _target_: torch_proxpi.tasks.reach2d.Reach2DTask
total_timesteps: 60000
episode_steps: 100
reward:
  progress: 10.0
  distance: 1.0
  control: 0.01
  precision: 2.0
  precision_length: 0.01
