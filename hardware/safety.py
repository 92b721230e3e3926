"""The safety filter every joint command passes before it reaches a backend.

Backends accept only :class:`SafeTarget` objects, and only :class:`SafetyFilter` can make one, so no
controller output (NaN, inf, 1e9, a jump across the workspace) can reach the robot unfiltered.

The filter works on the commanded signal at the servo rate (1 kHz), like libfranka's rate limiter,
but keeps every limit exactly, not just approximately: each tick it picks the acceleration closest
to the one that tracks the reference, among those that keep jerk and acceleration within bounds
*and* leave a braking manoeuvre (jerk down to full deceleration, hold it until stopped) that stays
inside the position box and under Franka's position-dependent velocity limits. Braking from the
next state is always the continuation of the braking manoeuvre checked one tick earlier, so a safe
choice exists at every tick once the filter starts at rest inside the box.
"""
from __future__ import annotations

import math

import numpy as np

from torch_proxpi.hardware.limits import LIMIT_EPS, SERVO_DT, JointLimits

_TOKEN = object()
_BISECTIONS = 12  # resolution (hi - lo) / 4096 of the safe acceleration bound
# Reference tracking: time-optimal approach (deceleration a fraction of the limit, leaving room for
# the jerk-limited end of it) far from the reference, a critically damped PD of bandwidth omega near
# it, so the jerk limit is not hit in small corrections (a deadbeat law chatters around the target).
_TRACKING_DECELERATION = 0.5
_TRACKING_BANDWIDTH = 40.0  # rad/s


class SafeTarget:
    """A joint position (and velocity) command that passed the safety filter; read-only."""

    __slots__ = ("q", "dq")

    def __init__(self, q: np.ndarray, dq: np.ndarray, *, _token: object = None):
        if _token is not _TOKEN:
            raise TypeError("SafeTarget: only SafetyFilter.step makes safe targets; pass commands through it")
        q, dq = np.array(q, dtype=np.float64), np.array(dq, dtype=np.float64)
        q.flags.writeable = False
        dq.flags.writeable = False
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "dq", dq)

    def __setattr__(self, name, value):
        raise AttributeError("SafeTarget is read-only")


def require_safe(target: object) -> SafeTarget:
    """What a backend calls on every command it is handed: anything but a SafeTarget is refused."""
    if not isinstance(target, SafeTarget):
        raise TypeError(f"command: expected a SafeTarget from SafetyFilter.step, got {type(target).__name__}")
    return target


class SafetyFilter:
    """Turns any reference into a command sequence within the FR3's position, velocity,
    acceleration and jerk limits, one servo tick (``dt``) at a time.

    ``reset(q)`` starts it at rest at the measured position; ``step(reference)`` returns the next
    command; ``hold()`` brakes to rest without turning back. Non-finite references are held the
    same way, never passed on.
    """

    def __init__(self, limits: JointLimits, dt: float = SERVO_DT):
        if not 0.0 < dt <= 0.01:
            raise ValueError(f"dt: expected a servo period in (0, 0.01] s, got {dt!r}")
        self.limits = limits
        self.dt = float(dt)
        for edge in (limits.box_low, limits.box_high):
            low, high = limits.velocity_bounds(edge)
            if np.any(low >= 0.0) or np.any(high <= 0.0):
                raise ValueError(f"position_margin {limits.position_margin}: too small, the FR3 velocity "
                                 f"limits at the box edge {edge.round(4).tolist()} leave no motion")
        # Per-joint constants as Python floats: on 7 joints scalar math is several times faster than
        # numpy, and the servo loop runs this 1000 times a second.
        self._acc = limits.acceleration.tolist()
        self._jerk_step = (limits.jerk * self.dt).tolist()  # largest acceleration change per tick
        self._ramp_ticks = int(np.ceil(np.max(2.0 * limits.acceleration / (limits.jerk * self.dt))))
        self._gain = limits.curve_gain.tolist()
        self._offset = (limits.curve_offset + LIMIT_EPS).tolist()
        self._vmax = (limits.velocity - LIMIT_EPS).tolist()
        self._box_low, self._box_high = limits.box_low.tolist(), limits.box_high.tolist()
        self._curve_lower, self._curve_upper = limits.curve_lower.tolist(), limits.curve_upper.tolist()
        self._joint = list(zip(self._acc, self._jerk_step, self._gain, self._offset, self._vmax, self._box_low,
                               self._box_high, self._curve_lower, self._curve_upper))
        self._p: list[float] | None = None
        self._hold_at: np.ndarray | None = None  # where hold() (or a non-finite reference) stops
        self._v: list[float] = []
        self._a: list[float] = []
        self.rejected = 0  # non-finite references held
        self.infeasible = 0  # joint-ticks without a safe acceleration (never expected; counted, then braked)

    # --- state -------------------------------------------------------------------------------
    def reset(self, q: np.ndarray) -> None:
        """Start at rest at the measured joint positions ``q``; refuses a start outside the box."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (7,) or not np.all(np.isfinite(q)):
            raise ValueError(f"measured joint positions: expected 7 finite numbers, got {q!r}")
        outside = np.flatnonzero((q < self.limits.box_low) | (q > self.limits.box_high))
        if outside.size:
            i = int(outside[0])
            raise ValueError(
                f"joint {i + 1} is at {q[i]:.4f} rad, outside the commandable range "
                f"[{self.limits.box_low[i]:.4f}, {self.limits.box_high[i]:.4f}] (hard limits less "
                f"{self.limits.position_margin} rad); move it inside by hand (guiding mode) before starting")
        self._p, self._v, self._a = q.tolist(), [0.0] * 7, [0.0] * 7
        self._hold_at = None

    @property
    def position(self) -> np.ndarray:
        """The last commanded joint positions."""
        self._require_reset()
        return np.array(self._p)

    @property
    def at_rest(self) -> bool:
        """Commanded speed below 1e-6 rad/s (far below the FR3's encoder noise) and no acceleration."""
        self._require_reset()
        return all(abs(v) < 1e-6 for v in self._v) and all(abs(a) < 1e-3 for a in self._a)

    def stopping_point(self) -> np.ndarray:
        """Where braking now at the full deceleration, after the jerk-limited ramp to it, brings the
        commanded motion to rest: the reference that stops the arm without turning it back."""
        self._require_reset()
        p, v = np.array(self._p), np.array(self._v)
        return p + v * np.abs(v) / (2.0 * self.limits.acceleration) + v * self._ramp_ticks * self.dt

    def hold(self) -> SafeTarget:
        """Brake to rest (at the stopping point) and stay there."""
        self._require_reset()
        if self._hold_at is None:
            self._hold_at = self.stopping_point()
        return self._step(self._hold_at)

    # --- one tick ----------------------------------------------------------------------------
    def step(self, reference) -> SafeTarget:
        """The next command towards ``reference`` [7]; a non-finite one is held instead."""
        self._require_reset()
        r = np.asarray(reference, dtype=np.float64)
        if r.shape != (7,):
            raise ValueError(f"reference: expected 7 joint positions, got shape {r.shape}")
        if not np.all(np.isfinite(r)):
            self.rejected += 1
            return self.hold()
        self._hold_at = None
        return self._step(r)

    def _step(self, r: np.ndarray) -> SafeTarget:
        """One tick towards ``r``, all in Python floats: track, then keep the tracking acceleration if
        a quick sufficient test clears it (most ticks), else search the exact safe bound."""
        dt, ramp = self.dt, self._ramp_ticks
        for i, reference in enumerate(r.tolist()):
            acc, jerk_step, gain, offset, vmax, low, high, curve_low, curve_up = self._joint[i]
            p, v, a_now = self._p[i], self._v[i], self._a[i]
            # Tracking: time-optimal approach far from the reference, critically damped PD near it,
            # within the position-dependent velocity limits (libfranka's bounds, written out).
            e = min(max(reference, low), high) - p
            speed = min(0.5 * _TRACKING_BANDWIDTH * abs(e), math.sqrt(2.0 * _TRACKING_DECELERATION * acc * abs(e)))
            upper = min(vmax, max(-LIMIT_EPS, math.sqrt(max(0.0, gain * (curve_up - p))) - offset))
            lower = max(-vmax, min(LIMIT_EPS, offset - math.sqrt(max(0.0, gain * (p - curve_low)))))
            v_des = min(max(speed if e >= 0.0 else -speed, lower), upper)
            lo = max(a_now - jerk_step, -acc)  # braking in +: safe in + by the invariant
            hi = min(a_now + jerk_step, acc)  # braking in -: safe in -
            a = min(max(2.0 * _TRACKING_BANDWIDTH * (v_des - v), lo), hi)
            if not self._clearly_safe(i, a):
                a = self._choose_acceleration(i, a, lo, hi)
            v += a * dt
            self._p[i], self._v[i], self._a[i] = p + v * dt, v, a
        return SafeTarget(self._p, self._v, _token=_TOKEN)

    def _clearly_safe(self, i: int, a: float) -> bool:
        """A sufficient test, both directions: after commanding ``a`` no point of a stop is faster
        than v_peak nor further than p_end, and both are within the limits there (the velocity curve
        is lowest at p_end). The exact check is :meth:`_stops`."""
        acc, _, gain, offset, vmax, low, high, curve_low, curve_up = self._joint[i]
        dt, ramp = self.dt, self._ramp_ticks
        v = self._v[i] + a * dt
        p = self._p[i] + v * dt
        for v, a, p, box_end, curve_end in ((v, a, p, high, curve_up), (-v, -a, -p, -low, -curve_low)):
            v_peak = max(v, 0.0) + max(a, 0.0) * dt * ramp
            p_end = p + v_peak * dt * (ramp + 1) + v_peak * v_peak / (2.0 * acc)
            if p_end > box_end or v_peak > vmax or v_peak > math.sqrt(max(0.0, gain * (curve_end - p_end))) - offset:
                return False
        return True

    def _choose_acceleration(self, i: int, wanted: float, lo: float, hi: float) -> float:
        """The acceleration of joint ``i`` in [lo, hi] closest to ``wanted`` that still leaves a safe
        stop in both directions (the joints do not couple).

        Braking in + (``lo``) is safe in + by the invariant, braking in - (``hi``) in -; when the wanted
        acceleration is unsafe on one side, bisection finds the boundary between it and that side's
        braking choice.
        """
        up, down = self._stops(i, 1.0, wanted), self._stops(i, -1.0, wanted)
        if up and down:
            return wanted
        if not up:  # the largest safe acceleration in [lo, wanted]
            a = self._boundary(i, 1.0, safe=lo, unsafe=wanted)
            fine = self._stops(i, -1.0, a)
        else:  # the smallest safe acceleration in [wanted, hi]
            a = self._boundary(i, -1.0, safe=hi, unsafe=wanted)
            fine = self._stops(i, 1.0, a)
        if not fine:
            self.infeasible += 1
            a = lo if self._v[i] >= 0.0 else hi
        return a

    def _boundary(self, i: int, side: float, safe: float, unsafe: float) -> float:
        if not self._stops(i, side, safe):
            return safe  # the caller's check of the other side decides; counted as infeasible there
        for _ in range(_BISECTIONS):
            mid = 0.5 * (safe + unsafe)
            if self._stops(i, side, mid):
                safe = mid
            else:
                unsafe = mid
        return safe

    def _stops(self, i: int, side: float, a: float) -> bool:
        """Would commanding acceleration ``a`` on joint ``i`` now leave a stop in direction ``side``
        (+1 / -1) inside the box and under the position-dependent velocity limit at every tick?

        The - direction is the + direction mirrored (p, v, a, box and curve negated).
        """
        dt, acc, jerk_step = self.dt, self._acc[i], self._jerk_step[i]
        gain, offset, vmax = self._gain[i], self._offset[i], self._vmax[i]
        box_end = self._box_high[i] if side > 0 else -self._box_low[i]
        curve_end = self._curve_upper[i] if side > 0 else -self._curve_lower[i]
        v = side * (self._v[i] + a * dt)
        p = side * self._p[i] + v * dt
        a = side * a
        # Quick sufficient test (most ticks, far from the limits): no point of the stop is faster than
        # v_peak nor further than p_end, and the curve is lowest at p_end.
        v_peak = max(v, 0.0) + max(a, 0.0) * dt * self._ramp_ticks
        p_end = p + v_peak * dt * (self._ramp_ticks + 1) + v_peak * v_peak / (2.0 * acc)
        if p_end <= box_end and v_peak <= vmax and \
                v_peak <= math.sqrt(max(0.0, gain * (curve_end - p_end))) - offset:
            return True
        for tick in range(self._ramp_ticks + 1):  # the next state, then jerk down to -acc
            if tick:
                a = max(a - jerk_step, -acc)
                v += a * dt
                p += v * dt
            if p > box_end:
                return False
            if v > 0.0 and v > min(vmax, math.sqrt(max(0.0, gain * (curve_end - p))) - offset):
                return False
            if v <= 0.0 and a <= 0.0:
                return True  # no further motion in +
        # Then constant -acc: the discrete path lies under the continuous parabola from (p, v), and on
        # that parabola the margin to the curve, as a function of the distance s left to the stop, is
        # g(s) = sqrt(K (s + d0)) - offset - sqrt(2 acc s): decreasing, or (K > 2 acc) decreasing then
        # increasing from s* = 2 acc d0 / (K - 2 acc). Its minimum over [0, s_r] is at min(s_r, s*).
        s_r = v * v / (2.0 * acc) if v > 0.0 else 0.0
        p_stop = p + s_r
        d0 = curve_end - p_stop
        if p_stop > box_end or d0 < 0.0:
            return False
        s = min(s_r, 2.0 * acc * d0 / (gain - 2.0 * acc)) if gain > 2.0 * acc else s_r
        return s_r == 0.0 or math.sqrt(gain * (s + d0)) - offset - math.sqrt(2.0 * acc * s) >= 0.0

    def _require_reset(self) -> None:
        if self._p is None:
            raise RuntimeError("SafetyFilter: expected reset(q) with the measured joint positions first")
