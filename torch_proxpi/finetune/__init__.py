"""Fine-tuning a learned prior through the MPPI controller (ProxPI's update is differentiable in U_p)."""
from torch_proxpi.finetune.losses import ActionDistillation, NominalDistillation, NominalTaskCost, WeightedObjective
from torch_proxpi.finetune.loop import FineTuneLoop, LoopSettings, World, read_curve, write_curve
from torch_proxpi.finetune.through_controller import ControllerOutput, ThroughController
from torch_proxpi.finetune.tuner import PriorFineTuner, TuningStep

__all__ = ["ActionDistillation", "ControllerOutput", "FineTuneLoop", "LoopSettings", "World", "read_curve", "write_curve",
           "NominalDistillation", "NominalTaskCost", "PriorFineTuner",
           "ThroughController", "TuningStep", "WeightedObjective"]
