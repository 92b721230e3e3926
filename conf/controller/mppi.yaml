# MPPI settings; the defaults are the task's Table I values (task.controller_defaults).
K: ${task.controller_defaults.K}
T: ${task.controller_defaults.T}
sigma_scale: 1.0          # multiplies the task's per-dimension sigma
lam: ${task.controller_defaults.lam}   # a number, or the task's {default: x, <scheme>: y}
noise: ${oc.select:task.controller_defaults.noise,gaussian}   # gaussian | single_instance | spline
knots: ${oc.select:task.controller_defaults.knots,null}       # noise=spline only: knots over the horizon (null: 4, at most T)
backend: ${oc.select:task.controller_defaults.backend,mujoco}   # planning model: torch (a twin) | mujoco (mujoco.rollout) | warp (MuJoCo Warp, the warp extra)
compile: false            # true: torch.compile the update and the cost (and a torch twin's rollout); the first replan compiles
