# @package _global_
# Fine-tune the learned prior through ProxPI on the OOD world (the controller as the teacher), then score it alone
# and under ProxPI and warm-start, in and out of distribution, on the tuning seeds and on held-out seeds.
#   python -m torch_proxpi +experiment=finetune task=nav2d        (and task=reach2d)
#   python -m torch_proxpi +experiment=finetune task=nav2d prior=sac_obstacle finetune.loss=distill_nominal finetune.rehearsal=0.5
#     (a prior that observes the obstacle, zeros in distribution: the detour is learnable)
# results.json: finetune.prior_alone_{id,ood}_{before,after} (held-out seeds confirm_seed..), finetune.tune (tuning
# seeds), finetune.before / finetune.after (every score), finetune.curve; learning_curve.csv and checkpoint.pt in the
# run's folder (an interrupted run resumes from it); finetune.png/.pdf from python -m torch_proxpi.report.
defaults:
  - override /scheme: proxpi
task:
  ood: true
seeds: 50
show_progress: false
diagnostics: false
finetune:
  #   task_cost: S(U_next) on the torch twin, its gradient through ProxPI's weights to the prior
  #   weighted_objective: sum_k w_k (S_k + alpha ||V_k - U_p||^2), a gradient path through the weights that
  #                needs no twin (the S_k are constants): tasks planned on MuJoCo
  #   distill_nominal: ||U_p - U_next||^2, the standard baseline (supervised distillation onto the improved plan)
  #   distill_actions: ||U_p[:, 0] - executed action||^2 (behaviour cloning of the executed actions)
  loss: task_cost
  iterations: 4          # each: the tuning seeds' OOD episodes as one batch, one Adam step per replan
  eval_every: 2          # held-out evaluation (prior alone, the run's scheme with it) every this many iterations
  fresh_placements: false  # true: iteration i plays seeds shifted by (i - 1) x seeds (new obstacle placements,
                           # all below the held-out confirm_seed: checked)
  prior_executes: 0.0    # fraction of the episodes whose plant follows the prior's own action while the controller
                         # labels it (DAgger's mixture; 0: the controller executes everywhere, behaviour cloning)
  replay_steps: 0        # after each iteration's episodes: optimizer steps of action distillation on minibatches
  replay_batch: 256      #   of every labelled state so far (DAgger's aggregated dataset); 0: none
  rehearsal: 0.0         # weight of the ID episodes' loss run beside the OOD ones (0: none)
  learning_rate: 1.0e-3
  max_grad_norm: null
  compare: [warmstart]   # scored with the prior beside the run's scheme, before and after
  confirm_seed: 1000     # held-out seeds: confirm_seed .. confirm_seed + confirm_seeds - 1
  confirm_seeds: null    # null: as many as the tuning seeds
  new_target:            # task=fr3_switch (one robot per run): tuned and scored alone on a batch of simulated FR3s
    episode_steps: 250   #   commanded the switched target from the start (ID: the training target), this long;
    compare_seeds: 8     #   then on this many held-out seeds through task=fr3_switch itself (the switch
    K_tuned: 8           #   mid-episode): the run's scheme with the tuned prior at K_tuned samples
    K_original: 32       #   against it with the original prior at K_original (Table I)
hydra:
  run:
    dir: outputs/finetune/${hydra:runtime.choices.task}
