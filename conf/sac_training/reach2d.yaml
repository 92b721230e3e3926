# SAC training of the reach2d prior; the plant and its ID world are conf/task/reach2d.yaml, as in the app.
total_timesteps: 60000
reward:
  progress: 10.0
  distance: 1.0
  control: 0.01
  # The bonus's slope must reach the last ~10 cm: at length 0.01 it was flat beyond 3 cm, and the
  # prior stopped 2-8 cm short where only the shallow distance term pulled.
  precision: 5.0
  precision_length: 0.05
# SAC's automatic temperature holds the mean entropy at this target (auto: -3, one nat per action
# dimension). The bang-bang reach saturates tanh and has very low entropy, so at -3 the states at the
# target got std ~0.4: torque noise that random-walks the undriven arm by centimetres, which hides
# the precision bonus from the critic and leaves the deterministic mean stopping short.
target_entropy: -9.0
