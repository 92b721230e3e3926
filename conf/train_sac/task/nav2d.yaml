name: nav2d
env:
  _target_: torch_proxpi.tasks.nav2d.Nav2DTask
total_timesteps: 30000
episode_steps: 100
reward:
  progress: 10.0
  distance: 0.1
  control: 0.01
  precision: 1.0
  precision_length: 0.05
