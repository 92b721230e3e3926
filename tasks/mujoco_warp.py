"""The "warp" planning backend: MuJoCo Warp steps B x K worlds together on the controller's device.

The same predictions as :class:`~torch_proxpi.tasks.mujoco_rollout.MujocoPlanningModel` (the task
state at each control-step boundary, then the sensor readings of that boundary state), computed in
float32 by MJWarp. States, controls and predictions stay torch tensors on the device: the Warp arrays
are read and written through zero-copy torch views (``wp.to_torch``), never through numpy.

Per-seed scene geometry (the FR3's sphere) lives in per-world model fields: the seeds' compiled
planning models are compared field by field, and every field where they differ (the obstacle
geom's position, size and bounds) gets one row per seed through MJWarp's batched model fields.
Worlds are ordered sample-major (world ``k * B + b`` is sample k of problem b), so a batched field
of B rows serves any K: MJWarp reads row ``world % B``.

``mujoco_warp`` and ``warp`` are imported only when this backend is built (the ``warp`` extra).
"""
from __future__ import annotations

import dataclasses
from contextlib import nullcontext
from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np
import torch
from torch import Tensor

from torch_proxpi.tasks.mujoco_state import FULL_PHYSICS
from torch_proxpi.contract.planning import check_rollout_inputs

EXTRA_HINT = 'controller.backend=warp needs MuJoCo Warp: pip install -e ".[warp]"'
# Overflows that drop contacts or constraints (the solver's iteration limit is not one of them).
_FATAL_OVERFLOWS = ("NEFC", "NJMAX_NNZ", "BROADPHASE", "NARROWPHASE", "CCD", "HFIELD", "NVMAX")


def import_warp() -> tuple[Any, Any]:
    """(warp, mujoco_warp), or an ImportError that names the extra to install."""
    try:
        import mujoco_warp
        import warp
    except ImportError as error:
        raise ImportError(f"{EXTRA_HINT} ({error})") from error
    warp.config.log_level = warp.LOG_WARNING  # no line per compiled kernel module in the app's output
    warp.init()
    return warp, mujoco_warp


def physics_slices(model: mujoco.MjModel) -> dict[str, slice]:
    """Where time, qpos, qvel and act sit in the full physics state; an error if it holds anything else
    (actuator or sensor history, plugin state), which this backend does not carry between worlds."""
    sizes = {"time": mujoco.mjtState.mjSTATE_TIME, "qpos": mujoco.mjtState.mjSTATE_QPOS,
             "qvel": mujoco.mjtState.mjSTATE_QVEL, "act": mujoco.mjtState.mjSTATE_ACT}
    slices, start = {}, 0
    for name, part in sizes.items():
        n = mujoco.mj_stateSize(model, part)
        slices[name] = slice(start, start + n)
        start += n
    extra = mujoco.mj_stateSize(model, FULL_PHYSICS) - start
    if extra:
        raise ValueError(f"model: its full physics state holds {extra} entries beyond (time, qpos, qvel, act) "
                         f"(history or plugin state), which controller.backend=warp does not carry; use mujoco")
    return slices


class WarpPlanningModel:
    """Predicts by stepping B x K MJWarp worlds, holding each control for the physics sub-steps.

    models: one compiled planning model per problem (seed), all of one size signature; where they
        differ, the field must be one MJWarp batches per world (positions, sizes, gains), else an error.
    nconmax / njmax: contacts and constraint rows allocated per world (generous for a robot on a floor:
        a standing G1 holds about 8 contacts); a rollout that overflows them is an error naming the
        bound, never silently dropped contacts.
    The Warp model and data are built on the device of the first rollout's actions (the controller's).
    """

    def __init__(self, models: Sequence[mujoco.MjModel], substeps: int, sensors: bool = True,
                 nconmax: int = 64, njmax: int = 256):
        if substeps < 1:
            raise ValueError(f"substeps: expected >= 1 physics steps per control period, got {substeps}")
        self.wp, self.mjw = import_warp()
        self.models = list(models)
        if not self.models:
            raise ValueError("models: expected one planning model per problem, got none")
        m = self.models[0]
        self.substeps = substeps
        self.sensors = sensors
        self.nu = m.nu
        self._slices = physics_slices(m)
        self._state_size = mujoco.mj_stateSize(m, FULL_PHYSICS)
        self._nsensor = m.nsensordata if sensors else 0
        self.nconmax = nconmax
        self.njmax = njmax
        self._overflow = self.mjw.OverflowType
        self._device = None  # the warp device the model lives on, set on the first rollout
        self._model = None
        self._datas: dict[int, Any] = {}  # nworld -> Data
        self._graphs: dict[int, Any] = {}  # nworld -> captured step (CUDA only)

    @property
    def prediction_size(self) -> int:
        return self._state_size + self._nsensor

    def rollout(self, state: Tensor, actions: Tensor) -> Tensor:
        check_rollout_inputs(state, actions, self._state_size, self.nu)
        B, K, T, nu = actions.shape
        if B != len(self.models):
            raise ValueError(f"state: expected B={len(self.models)} (one per planning model), got {B}")
        wp = self.wp
        device = self._bind(actions.device)
        stream = wp.stream_from_torch(torch.cuda.current_stream(actions.device)) if device.is_cuda else None
        with wp.ScopedDevice(device), wp.ScopedStream(stream) if stream is not None else nullcontext():
            data, view = self._data(B * K)
            start = state.detach().to(actions.device, torch.float32)
            # sample-major worlds: world k * B + b starts from problem b's state
            for name, part in self._slices.items():
                if part.stop > part.start:
                    target = view[name] if name != "time" else view[name][:, None]
                    target.copy_(start[:, part].repeat(K, 1))
            view["qacc_warmstart"].zero_()  # no solver warm start carried over: a rollout starts from its state alone
            view["overflow"].zero_()
            controls = actions.detach().to(torch.float32).transpose(0, 1).reshape(K * B, T, nu)
            out = torch.empty(K * B, T, self._state_size + self._nsensor, device=actions.device)
            self._run(data, view, controls, out, T)
            self._check_overflow(view["overflow"])
        predicted = out.reshape(K, B, T, -1).transpose(0, 1)
        return predicted.to(dtype=actions.dtype)

    def close(self) -> None:
        """Drop the device arrays (the kernels stay in Warp's cache)."""
        self._datas.clear()
        self._graphs.clear()
        self._model = None
        self._device = None

    def __enter__(self) -> "WarpPlanningModel":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ stepping
    def _run(self, data, view: "_TorchViews", controls: Tensor, out: Tensor, T: int) -> None:
        s = self.substeps
        states = self._state_size
        # A step's sensors are those of the state it starts from: the readings of boundary t come
        # with the first step of period t + 1, and one more step reads the last boundary.
        steps = T * s + (1 if self.sensors else 0)
        for i in range(steps):
            view["ctrl"].copy_(controls[:, min(i // s, T - 1)])
            self._step(data)
            if self.sensors and i >= s and i % s == 0:
                out[:, i // s - 1, states:] = view["sensordata"]
            if (i + 1) % s == 0 and i + 1 <= T * s:
                row = out[:, (i + 1) // s - 1]
                for name, part in self._slices.items():
                    if part.stop > part.start:
                        row[:, part] = view[name] if name != "time" else view[name][:, None]

    def _step(self, data) -> None:
        graph = self._graphs.get(data.nworld)
        if graph is not None:
            self.wp.capture_launch(graph)
        else:
            self.mjw.step(self._model, data)

    def _check_overflow(self, overflow: Tensor) -> None:
        bits = 0
        for flags in overflow.unique().tolist():  # one small transfer per rollout
            bits |= int(flags)
        hit = [name for name in _FATAL_OVERFLOWS if bits & int(getattr(self._overflow, name))]
        if hit:
            raise RuntimeError(f"warp planning model: {', '.join(hit)} overflow in a rollout (contacts or "
                               f"constraints dropped); raise nconmax (now {self.nconmax}) / njmax (now {self.njmax})")

    # ------------------------------------------------------------------ building on the device
    def _bind(self, torch_device: torch.device):
        device = self.wp.device_from_torch(torch_device)
        if self._device is None:
            self._device = device
            with self.wp.ScopedDevice(device):
                self._model = per_world_model(self.wp, self.mjw, self.models)
                self._static_frames = static_geom_frames(self.models)
        elif device != self._device:
            raise ValueError(f"actions: expected them on {self._device} (where this planning model lives), "
                             f"got {torch_device}")
        return device

    def _data(self, nworld: int) -> tuple[Any, "_TorchViews"]:
        """The data of ``nworld`` worlds and its torch views, made once per world count."""
        if nworld not in self._datas:
            m = self.models[0]
            data = self.mjw.put_data(m, mujoco.MjData(m), nworld=nworld, nconmax=self.nconmax, njmax=self.njmax)
            views = _TorchViews(self.wp, data)
            if len(self._static_frames[0]) > 1:
                # MJWarp places world-attached geoms once, from the data it was given (the first seed's):
                # each world gets its own seed's placement, as its per-world geom_pos says.
                for name, frames in zip(("geom_xpos", "geom_xmat"), self._static_frames):
                    tiles = (nworld // len(frames),) + (1,) * (frames.dim() - 1)  # world k * B + b: problem b's
                    views[name].copy_(frames.to(views[name].device).repeat(tiles))
            self._datas[nworld] = data, views
            if self._device.is_cuda and self.wp.is_mempool_enabled(self._device):
                self._capture(nworld, data)
        return self._datas[nworld]

    def _capture(self, nworld: int, data) -> None:
        """One CUDA graph per world count for a physics step (as mjlab does): kernels launch as one."""
        self.mjw.step(self._model, data)  # compile the kernels before capturing
        with self.wp.ScopedCapture() as capture:
            self.mjw.step(self._model, data)
        self._graphs[nworld] = capture.graph


def per_world_model(wp, mjw, models: Sequence[mujoco.MjModel]):
    """The MJWarp model of ``models`` (one per problem) on the current device: one row per problem in
    every batchable field where they differ; an error naming the field where a non-batchable one does."""
    first = models[0]
    varying = differing_fields(models, mjw.Model)
    model = mjw.put_model(first, batch_sizes={name: len(models) for name in varying})
    for name in varying:
        field = getattr(model, name)
        tail = field.shape[1:] + getattr(field.dtype, "_shape_", ())
        field.assign(np.stack([np.asarray(getattr(m, name), dtype=np.float64).reshape(tail) for m in models]))
    return model


def static_geom_frames(models: Sequence[mujoco.MjModel]) -> tuple[Tensor, Tensor]:
    """(geom_xpos [P, ngeom, 3], geom_xmat [P, ngeom, 3, 3]) of each problem's model at rest, P = 1 when they all
    share one model: where each world's world-attached geoms (an obstacle) sit, which MJWarp never recomputes."""
    distinct = {id(m): m for m in models}
    if len(distinct) == 1:
        models = models[:1]
    positions, orientations = [], []
    for m in models:
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        positions.append(d.geom_xpos.copy())
        orientations.append(d.geom_xmat.reshape(-1, 3, 3))
    return (torch.as_tensor(np.stack(positions), dtype=torch.float32),
            torch.as_tensor(np.stack(orientations), dtype=torch.float32))


def differing_fields(models: Sequence[mujoco.MjModel], warp_model_type: type) -> list[str]:
    """The MjModel arrays MJWarp holds whose values differ between ``models``, each one that it batches per
    world (its ``Model`` field has a leading ``*`` dimension); an error naming any that it cannot batch."""
    distinct = list({id(m): m for m in models}.values())
    if len(distinct) == 1:
        return []
    first = distinct[0]
    held = {f.name: f.type for f in dataclasses.fields(warp_model_type)}
    batchable = {name for name, kind in held.items() if getattr(kind, "shape", ())[:1] == ("*",)}
    varying, fixed = [], []
    for name in dir(first):
        value = getattr(first, name)
        if name not in held or not isinstance(value, np.ndarray):
            continue  # what MJWarp does not hold (MuJoCo's own mid-phase BVH, names) never reaches Warp
        if all(np.array_equal(getattr(m, name), value) for m in distinct[1:]):
            continue
        (varying if name in batchable else fixed).append(name)
    fixed += [f"opt.{name}" for name in _option_names(first.opt)
              if any(not np.array_equal(getattr(m.opt, name), getattr(first.opt, name)) for m in distinct[1:])]
    if fixed:
        raise ValueError(f"models: the problems' planning models differ in {fixed}, which MuJoCo Warp cannot hold "
                         f"per world (only fields such as geom_pos, geom_size may differ); give every seed the same")
    return varying


def _option_names(options: mujoco.MjOption) -> list[str]:
    return [n for n in dir(options) if not n.startswith("_") and isinstance(getattr(options, n), (int, float, np.ndarray))]


class _TorchViews:
    """Zero-copy torch views of the Warp data arrays a rollout reads and writes, made once per name."""

    def __init__(self, wp, data):
        self._wp, self._data, self._views = wp, data, {}

    def __getitem__(self, name: str) -> Tensor:
        if name not in self._views:
            self._views[name] = self._wp.to_torch(getattr(self._data, name))
        return self._views[name]
