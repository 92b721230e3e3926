# @package _global_
# The ood_table experiment on the held-out seeds 1000-1049 (the paper's tables use seeds 0-49,
# on which the scenarios, priors and settings were chosen).
#   python -m torch_proxpi +experiment=ood_table_heldout
#   python -m torch_proxpi.report outputs/ood_table_heldout
defaults:
  - ood_table
seed: 1000
hydra:
  sweep:
    dir: outputs/ood_table_heldout
