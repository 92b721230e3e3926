# 2D reaching (paper Sec. IV-A): a torque-driven planar 3-DoF arm brings its end effector to a target.
# ood: true adds one cylinder across each seed's straight end-effector route (unseen by the SAC prior).
_target_: torch_proxpi.tasks.reach2d.Reach2DTask
_convert_: all
ood: false
control_dt: 0.05       # [s] one MPPI action (normalised torques), held for the physics sub-steps
physics_dt: 0.025      # [s] MuJoCo timestep (Euler, implicit joint damping); the twin matches it exactly
episode_steps: 100     # 5 s: a good controller arrives after ~3 s, the last 25% scores progress
robot:
  link_lengths: [0.35, 0.30, 0.25]  # [m]
  link_masses: [1.0, 0.8, 0.5]      # [kg] uniform rods
  link_radius: 0.025                # [m] capsule radius (collision shape)
  damping: [1.0, 0.6, 0.3]          # [N m s/rad]
  armature: [0.01, 0.01, 0.01]      # [kg m^2]
  torque_limits: [3.0, 2.0, 1.0]    # [N m] torque at action +-1
scenario:
  shoulder_range: [-3.14159, 3.14159]  # q1 of sampled start and goal configurations
  elbow_range: [-2.2, 2.2]             # q2, q3 of sampled start and goal configurations
  travel: [0.45, 0.9]                  # [m] start-to-target end-effector distance
  end_effector_radius: [0.45, 0.75]    # [m] base distance of start and target end effectors
  # Screening disc at the route's midpoint: defines the ID start/target distribution (the SAC
  # prior's training set); changing these four changes which draws are accepted.
  screen_radius: 0.08                  # [m]
  screen_fraction: 0.5                 # along the straight end-effector route
  clearance: 0.05                      # [m] disc-to-arm gap at start and goal
  passage: 0.12                        # [m] disc-to-elbow-circle gap
  # OOD cylinder: at the screening point, shifted away from the base so the straight route only
  # cuts its base side; the arm detours by a short dip towards the base.
  obstacle_radius: 0.15                # [m] covers the outer side, where the links would hit it
  overlap: 0.03                        # [m] depth the straight end-effector route cuts into it (at 0.01 an earlier SAC prior slipped past on 9/50 seeds)
  max_draws: 10000
cost:
  goal: 1.5         # per step, per metre from end effector to target
  terminal: 6.0     # per metre at the horizon's end
  effort: 0.03      # per step, per squared normalised torque
  velocity: 0.015   # per step, per squared joint speed
  obstacle: 600.0   # per step, per metre a link reaches into an inflated obstacle
  margin: 0.03      # [m] safety margin on the obstacle radius
controller_defaults:   # Table I
  backend: torch   # the exact torch twin (mujoco: mujoco.rollout, the same physics, ~100x slower here)
  K: 64
  T: 20
  sigma: 0.10
  lam: 0.1
  alpha: 0.1
