"""The "mujoco" planning backend: ``mujoco.rollout`` over the plant's own models, in C threads."""
from __future__ import annotations

import os
from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.tasks.planning import check_rollout_inputs

_STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


class MujocoPlanningModel:
    """Predicts states by stepping copies of the plant, holding each control for the sub-steps.

    ``mujoco.rollout`` applies one control per physics step and records every step, so controls are
    repeated ``substeps`` times and the state is read at each control-step boundary. The thread pool
    is persistent; call :meth:`close` (or use ``with``) to stop it.
    """

    def __init__(self, models: Sequence[mujoco.MjModel], substeps: int, nthread: int | None = None):
        self.models = list(models)
        self.substeps = substeps
        m = self.models[0]
        self.nq, self.nv, self.nu = m.nq, m.nv, m.nu
        self._nstate = mujoco.mj_stateSize(m, _STATE_SPEC)
        # FULLPHYSICS lays out (time, qpos, qvel, ...): qpos starts after the time entry.
        self._qpos_at = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_TIME)
        nthread = (os.cpu_count() or 1) if nthread is None else nthread
        self._pool = mujoco.rollout.Rollout(nthread=nthread)
        self._datas = [mujoco.MjData(m) for _ in range(max(nthread, 1))]
        self._batch_models: dict[int, list[mujoco.MjModel]] = {}

    def rollout(self, state: Tensor, actions: Tensor) -> Tensor:
        check_rollout_inputs(state, actions, self.nq + self.nv, self.nu)
        B, K, T, nu = actions.shape
        if B != len(self.models):
            raise ValueError(f"state: expected B={len(self.models)} (one per plant model), got {B}")
        x0 = np.zeros((B * K, self._nstate))
        x0[:, self._qpos_at:self._qpos_at + self.nq + self.nv] = (
            state.detach().cpu().double().numpy().repeat(K, axis=0))
        controls = np.repeat(actions.detach().cpu().double().numpy(), self.substeps, axis=2).reshape(B * K, T * self.substeps, nu)
        out, _ = self._pool.rollout(self._models_for(K), self._datas, x0, controls)
        boundary = out[:, self.substeps - 1::self.substeps, self._qpos_at:self._qpos_at + self.nq + self.nv]
        return torch.from_numpy(boundary.reshape(B, K, T, -1)).to(device=actions.device, dtype=actions.dtype)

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
