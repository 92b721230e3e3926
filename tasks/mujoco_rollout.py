"""The "mujoco" planning backend: ``mujoco.rollout`` over copies of the plant's models, in C threads."""
from __future__ import annotations

from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.contract.planning import check_rollout_inputs
from torch_proxpi.tasks.mujoco_state import StateLayout, full_physics_size


class MujocoPlanningModel:
    """Predicts by stepping copies of the plant, holding each control for the physics sub-steps.

    ``mujoco.rollout`` applies one control per physics step and records every step, so controls are
    repeated ``substeps`` times and the prediction is read at each control-step boundary: the task
    state (``layout``), followed by the sensor readings when ``sensors`` is true. Rollouts start from
    the full physics state (time, qpos, qvel, activations, ...), so nothing of the plant is dropped.

    The planning models may be coarser than the plant (a longer timestep, fewer sub-steps) but must
    share its size signature. ``threads``: CPU threads of the persistent pool; 1 runs in the calling
    thread (a one-thread pool is slower than none). Call :meth:`close` (or use ``with``) to stop it.
    """

    def __init__(self, models: Sequence[mujoco.MjModel], substeps: int, layout: StateLayout,
                 threads: int = 1, sensors: bool = False):
        if threads < 1:
            raise ValueError(f"threads: expected >= 1, got {threads}")
        self.models = list(models)
        self.substeps = substeps
        self.layout = layout
        self.sensors = sensors
        m = self.models[0]
        self.nu = m.nu
        self._nphysics = full_physics_size(m)
        self._nsensor = m.nsensordata if sensors else 0
        nthread = threads if threads > 1 else 0
        self._pool = mujoco.rollout.Rollout(nthread=nthread)
        self._datas = [mujoco.MjData(m) for _ in range(max(nthread, 1))]
        self._batch_models: dict[int, list[mujoco.MjModel]] = {}

    @property
    def prediction_size(self) -> int:
        return self.layout.size + self._nsensor

    def rollout(self, state: Tensor, actions: Tensor) -> Tensor:
        check_rollout_inputs(state, actions, self.layout.size, self.nu)
        B, K, T, nu = actions.shape
        if B != len(self.models):
            raise ValueError(f"state: expected B={len(self.models)} (one per plant model), got {B}")
        x0 = self.layout.to_physics(state.detach().cpu().double().numpy()).repeat(K, axis=0)
        controls = np.repeat(actions.detach().cpu().double().numpy(), self.substeps, axis=2).reshape(B * K, -1, nu)
        if self.sensors:
            # A step's sensors are those of the state it starts from, so the readings of a boundary
            # state come with the step after it: one more physics step reads the last boundary.
            controls = np.concatenate((controls, controls[:, -1:]), axis=1)
        physics, sensordata = self._pool.rollout(self._models_for(K), self._datas, x0, controls)
        steps = T * self.substeps
        predicted = self.layout.from_physics(physics[:, self.substeps - 1:steps:self.substeps])
        if self.sensors:
            predicted = np.concatenate((predicted, sensordata[:, self.substeps:steps + 1:self.substeps]), axis=-1)
        return torch.from_numpy(predicted.reshape(B, K, T, -1)).to(device=actions.device, dtype=actions.dtype)

    def close(self) -> None:
        self._pool.close()

    def __enter__(self) -> "MujocoPlanningModel":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _models_for(self, K: int) -> list[mujoco.MjModel]:
        # Rollout b*K + k runs in seed b's model, where seed b's obstacle sits.
        if K not in self._batch_models:
            self._batch_models[K] = [m for m in self.models for _ in range(K)]
        return self._batch_models[K]
