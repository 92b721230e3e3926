"""LeRobot's ACT configured for the FR3 prior: joint positions and velocities in, a joint-target chunk out.

No camera: ``observation.state`` holds q [7] and ``observation.environment_state`` dq [7] (ACT wants a
non-image input besides the robot state, and the environment-state token serves). Without image features
ACT builds no ResNet backbone, so nothing is downloaded. The transformer is far smaller than LeRobot's
ALOHA defaults (dim 512, 3200 feed-forward, 4+1+4 layers), so that it trains in minutes on one CPU thread:
the task is one target. The CVAE encoder is off (``use_vae=False``): the demonstrations come from one
deterministic demonstrator, so there is no demonstrator style for its latent to encode, LeRobot's ACT
predicts with the latent at zero anyway, and it would double the training cost. Dropout is off for the
same reason (one demonstrator, 45 k frames; the held-out episodes show no overfitting).
"""
from __future__ import annotations

from torch_proxpi.priors.act.demos import ACTION_KEY, ENV_STATE_KEY, STATE_KEY
from torch_proxpi.priors.act.lerobot_api import ACTConfig, FeatureType, NormalizationMode, PolicyFeature
from torch_proxpi.tasks.fr3.target_reach import NUM_JOINTS

CHUNK_SIZE = 40  # the paper's 40-step joint-position chunk

MODEL_SIZE = {
    "dim_model": 64,
    "n_heads": 4,
    "dim_feedforward": 256,
    "n_encoder_layers": 2,
    "n_decoder_layers": 1,
    "use_vae": False,
    "dropout": 0.0,
}


def make_act_config(chunk_size: int = CHUNK_SIZE, **overrides) -> ACTConfig:
    """``overrides``: any ACTConfig field (e.g. dim_model) replacing MODEL_SIZE or LeRobot's default."""
    fields = {**MODEL_SIZE, **overrides}
    return ACTConfig(
        input_features={
            STATE_KEY: PolicyFeature(type=FeatureType.STATE, shape=(NUM_JOINTS,)),
            ENV_STATE_KEY: PolicyFeature(type=FeatureType.ENV, shape=(NUM_JOINTS,)),
        },
        output_features={ACTION_KEY: PolicyFeature(type=FeatureType.ACTION, shape=(NUM_JOINTS,))},
        normalization_mapping={
            "STATE": NormalizationMode.MEAN_STD,
            "ENV": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        },
        chunk_size=chunk_size,
        n_action_steps=chunk_size,
        pretrained_backbone_weights=None,
        device="cpu",
        **fields,
    )
