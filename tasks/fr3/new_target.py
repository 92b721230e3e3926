"""The FR3 target switch as a batch of simulated FR3s commanded the switched target from the start.

``task=fr3_switch`` drives one robot per run through the hardware ``FR3Env``, which cannot batch the
episodes fine-tuning learns from. This variant keeps its start postures (``target_reach.sample_start``),
its planning (obstacle-free MuJoCo rollouts, pose cost, start-posture nominal) and its targets, but its
plant is the reach task's batched MuJoCo plant, and the command is fixed for the whole episode: the
switched target out of distribution (``ood``), the ACT prior's training target in distribution. Progress
is eq. 25 from reset on (``switch_progress`` without a switch). The fine-tuning experiment tunes and
scores the prior alone on it; its own comparison of controllers runs through ``task=fr3_switch`` itself.
"""
from __future__ import annotations

from collections.abc import Sequence

from torch import Tensor

from torch_proxpi.contract.task import EpisodeTrace
from torch_proxpi.tasks.fr3 import target_reach
from torch_proxpi.tasks.fr3.switch import FR3SwitchTask
from torch_proxpi.tasks.fr3.task import FR3Episode, FR3ObstacleTask, PoseScene

REACH_STEPS = 250  # 5 s, as fr3_obstacle: the demonstrated reach converges in 3 s


class FR3NewTargetTask(FR3SwitchTask):
    """Takes fr3_switch's settings (``switch_time`` and ``robot`` are not used: no switch, no robot)."""

    name = "fr3_new_target"

    def __init__(self, episode_steps: int = REACH_STEPS, ood: bool = True, switch_time: float | None = None,
                 **switch_settings):
        # fr3_switch checks switch_time against its own episode; here nothing switches, so any valid one does
        super().__init__(episode_steps=episode_steps, ood=ood, switch_time=(1.0 - 0.25) * episode_steps *
                         switch_settings.get("control_dt", 0.02), **switch_settings)

    def problems(self, seeds: Sequence[int], ood: bool) -> list[FR3Episode]:
        position = self.switch_position if ood else self.target_position
        episodes = []
        for seed in seeds:
            start = target_reach.sample_start(self._start_model, int(seed))
            episodes.append(FR3Episode(model_key=None, qpos=start, ctrl=start, goal_position=position,
                                       goal_quat=self.goal_quat))
        return episodes

    def make_env(self, seeds: Sequence[int], ood: bool | None = None):
        """The batched simulated FR3 (one MuJoCo plant per seed), its target marker at the command."""
        return FR3ObstacleTask.make_env(self, seeds, ood)

    def progress(self, trace: EpisodeTrace, scene: PoseScene) -> Tensor:
        return FR3ObstacleTask.progress(self, trace, scene)
