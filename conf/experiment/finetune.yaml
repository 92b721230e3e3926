# @package _global_
# Fine-tune the obstacle-unaware SAC prior online through ProxPI on the OOD world, then score it alone and
# under ProxPI and warm-start, in and out of distribution, on the tuning seeds and on confirmation seeds.
#   python -m torch_proxpi +experiment=finetune task=nav2d        (and task=reach2d)
# results.json: finetune.prior_alone_{id,ood}_{before,after} (tuning seeds), finetune.confirm (seeds 1000+),
# finetune.before / finetune.after.<loss> (every score), finetune.history (loss per replan); finetune.png/.pdf.
defaults:
  - override /scheme: proxpi
task:
  ood: true
seeds: 50
show_progress: false
diagnostics: false
finetune:
  # The first is the headline; the others are baselines that take the controller's output as a constant label.
  #   task_cost: S(U_next) on the torch twin, its gradient through ProxPI's weights to the prior
  #   weighted_objective: sum_k w_k (S_k + alpha ||V_k - U_p||^2), a gradient path through the weights that
  #                needs no twin (the S_k are constants): tasks planned on MuJoCo, e.g.
  #                finetune.losses=[weighted_objective,distill_actions]
  #   distill_actions: ||U_p[:, 0] - executed action||^2      distill_nominal: ||U_p - U_next||^2
  losses: [task_cost, distill_actions]   # add distill_nominal for the same label without the gradient path
  episodes: 2            # online: one Adam step per replan, the run's seeds as one batch
  learning_rate: 1.0e-3
  max_grad_norm: null
  compare: [warmstart]   # scored with the prior beside the run's scheme
  confirm_seed: 1000     # confirmation seeds: confirm_seed .. confirm_seed + seeds - 1
hydra:
  run:
    dir: outputs/finetune/${hydra:runtime.choices.task}
