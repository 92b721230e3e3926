# 2D navigation (paper Sec. IV-A): a Summit-XLS-sized holonomic base drives to a goal in the plane.
# ood: true adds one cylinder on each seed's straight start-goal route (unseen by the SAC prior).
_target_: torch_proxpi.tasks.nav2d.Nav2DTask
_convert_: all
ood: false
control_dt: 0.1        # [s] one MPPI action, held for the physics sub-steps
physics_dt: 0.01       # [s] MuJoCo timestep (Euler); control_dt must be a multiple of it
episode_steps: 100     # 10 s: a good controller arrives after ~6 s, the last 25% scores progress
robot:
  footprint: [0.73, 0.61]  # [m] length x width
  height: 0.30
  mass: 65.0               # [kg]
  response_time: 0.1       # [s] velocity-servo time constant
  max_speed: 1.0           # [m/s] |v_x|, |v_y| bound (body frame)
  max_yaw_rate: 1.0        # [rad/s] |omega| bound
scenario:
  start_half_width: 1.0        # start (x, y) uniform in [-w, w]^2, yaw uniform
  goal_distance: [2.5, 3.5]    # [m] start-to-goal distance, uniform; direction uniform
  obstacle_radius: 0.3         # [m] the OOD cylinder
  obstacle_fraction: 0.5       # the cylinder sits at this fraction of the straight route
  obstacle_offset: 0.15        # [m] ... shifted this far to a random side: still on the route, no exact tie
cost:
  goal: 0.3         # per step, per metre to the goal
  terminal: 3.0     # per metre to the goal at the horizon's end
  effort: 0.03      # per step, per squared command
  obstacle: 300.0   # per step, per metre the footprint reaches into an inflated obstacle
  margin: 0.10      # [m] safety margin on the obstacle radius
controller_defaults:   # Table I
  backend: torch   # the exact torch twin (mujoco: mujoco.rollout, the same physics, ~100x slower here)
  K: 64
  T: 20
  sigma: 0.15
  lam: 0.1
  alpha: 2.0
