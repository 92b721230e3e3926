# SAC training of the nav2d prior; the plant and its ID world are conf/task/nav2d.yaml, as in the app.
total_timesteps: 30000
reward:
  progress: 10.0
  distance: 0.1
  control: 0.01
  precision: 1.0
  precision_length: 0.05
