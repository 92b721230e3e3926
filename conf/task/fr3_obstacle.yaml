# @package _global_
# FR3 obstacle reach (paper Sec. IV-A, Table IV "FR3 obstacle"): Menagerie's Franka FR3 brings its
# end effector to a commanded 6-DoF pose; the decision variable is the 7 joint-position targets,
# tracked by the model's position actuators (the paper's low-level PD).
# ood: true adds a sphere across the direct reach (unseen by the flow-matching prior).
# The task selects its own prior (a @package _global_ file may override the app's prior default).
defaults:
  - override /prior: flow
task:
  _target_: torch_proxpi.tasks.fr3.FR3ObstacleTask
  _convert_: all
  ood: false
  control_dt: 0.02       # [s] 50 Hz: one MPPI replan and one joint-target vector per period
  episode_steps: 250     # 5 s; the direct reach covers 98% of its way in 2 s, the last 25% scores progress
  plant:
    timestep: 0.002      # Menagerie's: 10 physics steps per control period
  planning:
    timestep: 0.01       # 2 steps per control period: one replan fits 20 ms on 2 cores (see benchmarks/bench_fr3_replan.py)
  scenario:
    posture_spread: [0.8, 0.5, 0.8, 0.6, 0.8, 0.6, 0.8]  # [rad] start/goal configurations: HOME +- spread
    workspace_low: [0.2, -0.5, 0.15]   # [m] box of commanded end-effector positions
    workspace_high: [0.8, 0.5, 0.8]
    min_travel: 0.2                    # [m] start-to-target end-effector distance
    min_rotation: 0.3                  # [rad] start-to-target end-effector rotation
    obstacle_radius: 0.08              # [m] the OOD sphere
    route_fraction: 0.5                # centred where the direct reach has covered half its joint-space way
    clearance: 0.05                    # [m] sphere-to-arm gap at start and goal, and sphere-to-floor
    max_draws: 500
    goal_position: null                # a fixed commanded pose (x, y, z) [m] for every seed instead of a random one
    goal_quat: null                    #   and its orientation (w, x, y, z)
    obstacle_centre: null              # a fixed OOD sphere centre instead of the route's
  reach:                 # the direct reach: IK goal configuration, critically damped joint motion (the prior's demonstrations)
    natural_frequency: 3.0 # [rad/s]: peak joint speed w / e = 1.1 per rad of travel
    duration: 3.0          # [s] demonstrated span (0.1% of the way left)
  cost:
    position: 50.0       # per step, per metre from the end effector to the target
    orientation: 15.0    # per step, per radian of end-effector rotation error
    terminal: 5.0        # extra weight of the last step's pose terms
    velocity: 0.1        # per step, per (rad/s)^2
    obstacle_zone: 0.05  # [m] zone around the obstacle the link distance sensors measure in (not scenario.clearance)
    obstacle: 300.0      # per step and link, times (intrusion / obstacle_zone)^2
    collision: 1000.0    # per step and link touching the obstacle
    floor: 1000.0        # per step with the arm on the floor
  controller_defaults:   # Table I
    backend: mujoco
    noise: single_instance   # Kim et al.: one constant perturbation per sample over the horizon
    K: 32
    T: 20
    sigma: [0.05, 0.05, 0.05, 0.05, 0.04, 0.04, 0.04]   # [rad] joints 1-4, 5-7
    lam: 30.0
    alpha: 1.0
