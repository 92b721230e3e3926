"""The safety filter: every command within the FR3's limits, whatever the reference (property-style,
seeded), and nothing but its output accepted by a backend."""
import numpy as np
import pytest

from torch_proxpi.hardware.backend import FR3_HOME
from torch_proxpi.hardware.fake import FakeBackend
from torch_proxpi.hardware.limits import JERK, LIMIT_EPS, Q_MAX, Q_MIN, SERVO_DT, VELOCITY, fr3_limits
from torch_proxpi.hardware.safety import SafeTarget, SafetyFilter

HOME = np.array(FR3_HOME)
LIMITS = fr3_limits()
ROUNDING = 1e-6  # relative slack for finite differences of float64 positions (jerk divides by dt^3)


def assert_within_limits(positions: np.ndarray, start: np.ndarray, limits=LIMITS, dt=SERVO_DT):
    """positions [N, 7], one per tick from rest at ``start``: every FR3 limit holds on the differences."""
    p = np.concatenate((np.stack([start] * 3), positions))  # at rest before the first command
    v = np.diff(p, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    j = np.diff(a, axis=0) / dt
    assert np.all(positions >= limits.box_low - 1e-12) and np.all(positions <= limits.box_high + 1e-12)
    low_prev, high_prev = limits.velocity_bounds(p[:-1])
    low_next, high_next = limits.velocity_bounds(p[1:])
    slack = ROUNDING * limits.velocity
    assert np.all(v <= np.minimum(high_prev, high_next) + slack), "position-dependent velocity limit (upper)"
    assert np.all(v >= np.maximum(low_prev, low_next) - slack), "position-dependent velocity limit (lower)"
    assert np.all(np.abs(a) <= limits.acceleration * (1 + ROUNDING)), np.abs(a).max()
    assert np.all(np.abs(j) <= limits.jerk * (1 + ROUNDING)), np.abs(j).max()


def references(rng: np.random.Generator, ticks: int, hold: int):
    """A hostile controller: jumps across and beyond the range, limits, NaN, inf, 1e9, random walks."""
    ref = HOME.copy()
    for k in range(ticks):
        if k % hold == 0:
            kind = rng.integers(7)
            if kind == 0:
                ref = rng.uniform(np.array(Q_MIN) - 1.0, np.array(Q_MAX) + 1.0)
            elif kind == 1:
                ref = np.where(rng.random(7) < 0.5, Q_MIN, Q_MAX).astype(float)
            elif kind == 2:
                ref = np.full(7, np.nan)
            elif kind == 3:
                ref = rng.choice([np.inf, -np.inf, 1e9, -1e9], size=7)
            elif kind == 4:
                ref = HOME + rng.normal(0.0, 0.5, 7)
            else:
                ref = ref.copy()
        if kind == 5:  # random walk, one step per tick
            ref = ref + rng.normal(0.0, 0.05, 7)
        if kind == 6:  # chatter between two far targets every tick
            ref = np.array(Q_MIN if k % 2 else Q_MAX, dtype=float)
        yield ref


@pytest.mark.parametrize("seed", range(4))
def test_no_command_violates_a_limit_whatever_the_reference(seed):
    rng = np.random.default_rng(seed)
    filt = SafetyFilter(LIMITS)
    filt.reset(HOME)
    commands = np.array([filt.step(r).q for r in references(rng, 6000, int(rng.integers(20, 400)))])
    assert_within_limits(commands, HOME)
    assert filt.infeasible == 0
    assert np.all(np.isfinite(commands))


def test_a_slowed_down_filter_keeps_its_slower_limits():
    limits = fr3_limits(dynamics_factor=0.3)
    filt = SafetyFilter(limits)
    filt.reset(HOME)
    rng = np.random.default_rng(7)
    commands = np.array([filt.step(r).q for r in references(rng, 4000, 150)])
    assert_within_limits(commands, HOME, limits)
    assert np.abs(np.diff(commands, axis=0)).max() / SERVO_DT <= 0.3 * max(VELOCITY)


def test_the_velocity_limit_brakes_before_the_end_stop():
    """Full speed at joint 1's upper limit: stops inside the box, below libfranka's velocity curve."""
    filt = SafetyFilter(LIMITS)
    start = HOME.copy()
    start[0] = -2.5
    filt.reset(start)
    far = start.copy()
    far[0] = 10.0  # beyond the limit: clipped to the box
    commands = np.array([filt.step(far).q for _ in range(4000)])
    assert_within_limits(commands, start)
    assert commands[:, 0].max() == pytest.approx(LIMITS.box_high[0], abs=1e-9)
    peak = np.abs(np.diff(commands[:, 0])).max() / SERVO_DT
    assert peak == pytest.approx(VELOCITY[0] - LIMIT_EPS, rel=1e-6)  # it did reach full speed


def test_tracks_a_reachable_reference_without_overshoot():
    filt = SafetyFilter(LIMITS)
    filt.reset(HOME)
    target = HOME + np.array([0.3, -0.2, 0.1, 0.25, -0.4, 0.2, 0.5])
    commands = np.array([filt.step(target).q for _ in range(1500)])
    assert np.abs(commands[-1] - target).max() < 1e-9
    overshoot = (commands - target) * np.sign(target - HOME)
    assert overshoot.max() <= 1e-12
    assert filt.at_rest


def test_non_finite_references_are_held_and_counted():
    filt = SafetyFilter(LIMITS)
    filt.reset(HOME)
    for bad in (np.full(7, np.nan), np.r_[np.inf, HOME[1:]]):
        assert np.array_equal(filt.step(bad).q, HOME)
    assert filt.rejected == 2


def test_hold_brakes_to_rest_where_the_arm_is():
    filt = SafetyFilter(LIMITS)
    filt.reset(HOME)
    far = HOME + 1.0
    moving = [filt.step(far).q for _ in range(200)]
    braking = [filt.hold().q for _ in range(800)]
    commands = np.array(moving + braking)
    assert_within_limits(commands, HOME)
    assert filt.at_rest
    speed = np.abs(np.diff(commands[199:201], axis=0)).max() / SERVO_DT
    travel = np.abs(braking[-1] - moving[-1]).max()
    assert travel <= speed ** 2 / (2 * LIMITS.acceleration[0]) + speed * 0.01  # a stop, not a return


def test_a_start_outside_the_commandable_range_is_refused_by_name():
    filt = SafetyFilter(LIMITS)
    start = HOME.copy()
    start[3] = -0.155  # inside the hard limit (-0.1518) but within the 0.01 rad margin
    with pytest.raises(ValueError, match=r"joint 4 is at -0\.1550 rad, outside the commandable range"):
        filt.reset(start)
    with pytest.raises(RuntimeError, match="reset"):
        filt.step(HOME)


def test_a_margin_that_leaves_no_motion_is_refused():
    with pytest.raises(ValueError, match="position_margin 0.0: too small"):
        SafetyFilter(fr3_limits(position_margin=0.0))


def test_backends_accept_only_filtered_targets():
    backend = FakeBackend()
    backend.connect()
    with pytest.raises(TypeError, match="expected a SafeTarget"):
        backend.command(HOME)
    with pytest.raises(TypeError, match="only SafetyFilter.step makes safe targets"):
        SafeTarget(HOME, np.zeros(7))
    filt = SafetyFilter(LIMITS)
    filt.reset(HOME)
    target = filt.step(HOME)
    with pytest.raises(ValueError):
        target.q[0] = 1e9  # read-only
    with pytest.raises(AttributeError):
        target.q = np.full(7, 1e9)
    backend.command(target)
    assert len(backend.commands) == 1


def test_limits_are_franka_published_numbers():
    """franka_description robots/fr3/joint_limits.yaml (b299b39) and libfranka rate_limiting.h (155ddac)."""
    assert Q_MIN == (-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159)
    assert Q_MAX == (2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159)
    assert VELOCITY == (2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26)
    assert LIMITS.acceleration.tolist() == [10.0 - 1e-3] * 7 and JERK == 5000.0
    low, high = LIMITS.velocity_bounds(np.zeros(7))  # mid-range: the constant limits less the tolerance
    assert np.allclose(high[[0, 1, 2, 4, 6]], np.array(VELOCITY)[[0, 1, 2, 4, 6]] - 1e-3)
    with pytest.raises(ValueError, match="dynamics_factor"):
        fr3_limits(dynamics_factor=1.5)
