name: reach2d
env:
  _target_: torch_proxpi.tasks.reach2d.Reach2DTask
total_timesteps: 60000
episode_steps: 100
reward:
  progress: 10.0
  distance: 0.1
  control: 0.01
  success: 0.5
  success_radius: 0.05
