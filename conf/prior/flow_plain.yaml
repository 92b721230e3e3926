# The FR3 flow prior as the paper describes it: the same network, demo seeds and training settings as
# prior=flow, trained on the obstacle-free IK demonstrations alone, without the DART perturbations of the
# executed targets. Its checkpoint is not committed yet (issue 16: it did not fit the session); make it with
#   python -m torch_proxpi.priors.flow_matching.demos --perturbation 0 --out outputs/fr3_demos_plain.pt
#   python -m torch_proxpi.priors.flow_matching.train --data outputs/fr3_demos_plain.pt \
#       --out priors/checkpoints/fr3_flow_plain.pt
defaults:
  - flow
  - _self_
checkpoint: fr3_flow_plain.pt   # a bare name: priors/checkpoints/fr3_flow_plain.pt
