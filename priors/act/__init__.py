"""LeRobot's ACT as a prior for the FR3 (needs the act extra): demonstrations, training, the Prior module.

Its training scenario is tasks/fr3/target_reach.py. Modules: ik (the demonstrator), demos (the LeRobotDataset),
policy_config / train (ACT and its training loop), prior (``ActPrior``, ``load_act_prior``), evaluate
(the prior alone in MuJoCo). Only lerobot_api imports LeRobot, after torchvision_compat; importing this
package imports neither.
"""
