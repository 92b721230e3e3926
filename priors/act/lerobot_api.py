"""The one door to LeRobot: everything of lerobot that this package uses, imported after the torchvision fix.

Import lerobot's classes from here, never from lerobot directly, so that torchvision_compat always runs first.
"""
from torch_proxpi.priors.act.torchvision_compat import ensure_torchvision_importable

try:
    import lerobot  # noqa: F401  (only to name the missing extra)
except ImportError as error:
    raise ImportError("the ACT prior needs LeRobot: pip install -c constraints.txt 'torch-proxpi[act]'") from error

ensure_torchvision_importable()

from lerobot.configs.types import FeatureType, NormalizationMode, PolicyFeature  # noqa: E402
from lerobot.datasets.lerobot_dataset import LeRobotDataset  # noqa: E402
from lerobot.policies.act.configuration_act import ACTConfig  # noqa: E402
from lerobot.policies.act.modeling_act import ACTPolicy  # noqa: E402

__all__ = ["ACTConfig", "ACTPolicy", "FeatureType", "LeRobotDataset", "NormalizationMode", "PolicyFeature"]
