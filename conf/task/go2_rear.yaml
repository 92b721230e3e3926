# @package _global_
# Go2 rear-up (paper Sec. IV, Table IV "Go2 rear-up"): Menagerie's Go2 with the PD its velocity
# policy was trained with (kp 25, kd 0.5); the decision variable is the 12 joint-position targets in
# MuJoCo actuator order (FL, FR, RL, RR x hip, thigh, calf), bounded by the joint ranges.
# ood: true commands the rear-up (base 0.65 m, nose pitched up 90 degrees: why 90 in
# tasks/locomotion/go2_rear.py); false commands the prior's own behaviour, standing at z_low, level.
# The task selects its own prior, the standing velocity policy (prior=rsl_rl swaps in the locally trained one).
defaults:
  - override /prior: unitree
task:
  _target_: torch_proxpi.tasks.locomotion.Go2RearTask
  _convert_: all
  ood: true
  control_dt: 0.02       # [s] 50 Hz, the policy's step: one replan and one target vector per period
  episode_steps: 150     # 3 s; the last 25% (0.75 s) scores progress
  plant:
    timestep: 0.005      # x 4 per control period: reproduces the policy's standalone behaviour
  planning:
    timestep: 0.01       # x 2 per control period: ranks samples as the plant physics does, at half the cost
  start:
    joint_angle: 0.05    # [rad] each seed offsets every joint uniformly within +-0.05 of the standing pose
  command:
    z_low: 0.31          # [m] eq. 26 (0 height progress); the ID standing height
    z_high: 0.65         # [m] eq. 26 (full height progress); the commanded base height
    pitch_deg: 90.0      # commanded nose-up pitch; phi = 1 - angle(nose, commanded nose) / pitch
  cost:                  # per control step, summed over the horizon (the cost scale: see the task module)
    height: 60.0         # per m^2 of base height error
    nose: 15.0            # per squared distance of the nose (unit body x-axis) from the commanded one
    roll: 15.0            # per squared vertical component of the body y-axis
    balance: 60.0        # per m^2 of capture point from the support feet's midpoint (hind feet when rearing)
    heading: 3.0         # per squared distance of the heading from the start's
    angular_velocity: 0.06   # per (rad/s)^2 of the base
    joint_velocity: 0.003    # per (rad/s)^2, summed over the joints
  controller_defaults:   # Table I
    backend: mujoco
    noise: spline        # 4 knots interpolated over the 40 steps (measured against i.i.d.: see the report)
    knots: 4
    K: 128
    T: 40
    sigma: 0.10
    lam: {default: 10.0, proxpi: 2.0}
    alpha: 5.0
