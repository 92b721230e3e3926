# @package _global_
# FR3 target switch (paper Sec. IV-E-2, Fig. 4): the arm is commanded the ACT prior's training target,
# and at switch_time the commanded position switches to one the prior never saw (orientation unchanged).
# The plant is the hardware FR3Env: the MuJoCo twin by default, the real robot with
#   task.robot=franky task.robot_host=172.16.0.2      (hardware/README.md: network, real-time kernel)
# One robot per run (seeds: 1 below; more are refused: run seeds as a multirun over seed=). Seed s is the start posture
# target_reach.sample_start(s), drawn from the distribution the prior's demonstrations start from (seeds
# 0-49 tune, 1000+ confirm), and seeds the twin's noise (zero by default); on the lock-step twin the
# same seed repeats the same episode exactly.
# ood: false keeps the training target for the whole episode (no switch).
# progress (results.json) is eq. 25 against the switched target over the final 25% of the episode,
# the position error relative to its value at the switch (tasks/fr3/switch_progress.py).
defaults:
  - override /prior: act
seeds: 1          # one robot per run
task:
  _target_: torch_proxpi.tasks.fr3.switch.FR3SwitchTask
  _convert_: all
  ood: true
  control_dt: 0.02         # [s] 50 Hz, the ACT prior's control period
  episode_steps: 800       # 16 s: converge to the training target, switch at 8.3 s, reach and hold the new one
  switch_time: 8.3         # [s] when the command switches
  target_position: [0.5, 0.0, 0.336]    # [m] flange, the ACT prior's training target
  switch_position: [0.4, 0.35, 0.336]   # [m] flange, the switched command
  goal_quat: [0.0, 0.9238795325112867, 0.3826834323650898, 0.0]   # (w, x, y, z): flange down, both targets
  robot: twin              # twin | franky (the real FR3 through franky-control, the robot extra)
  backend: null            # renamed task.robot; setting it is an error that says so
  robot_host: null         # franky: the FR3's FCI address
  twin:
    realtime: false        # true: paced on wall time, a slow planner misses deadlines as on the robot
    noise_q: 0.0           # [rad] std of the measured joint positions
    noise_dq: 0.0          # [rad/s] std of the measured joint velocities
    latency: 0.0           # [s] measurement delay, whole 1 ms cycles
  franky:
    realtime_kernel: true  # refuse to run without a PREEMPT_RT kernel (false only for franky-sim)
    stiffness: null        # [Nm/rad] x7 joint impedance, critically damped; null: libfranka's example gains
  max_stale: 0.02          # [s] without a new robot state: the robot's controller stalled, stop
  dynamics_factor: 1.0     # scales the safety layer's velocity, acceleration and jerk limits (0.3 for a first run)
  workspace_low: [-0.85, -0.85, 0.05]   # [m] box the flange must stay in (base frame): set it to your cell
  workspace_high: [0.85, 0.85, 1.25]
  plant:
    timestep: 0.002        # the simulated FR3 of render pictures only (the twin steps at the robot's 1 ms)
  planning:
    timestep: 0.01         # as fr3_obstacle: 2 steps per control period
  cost:                    # fr3_obstacle's pose cost; no obstacle here
    position: 50.0
    orientation: 15.0
    terminal: 5.0
    velocity: 0.1
  controller_defaults:     # Table I, FR3
    backend: mujoco
    noise: single_instance
    K: 32
    T: 20
    sigma: [0.05, 0.05, 0.05, 0.05, 0.04, 0.04, 0.04]
    lam: 30.0
    alpha: 1.0
