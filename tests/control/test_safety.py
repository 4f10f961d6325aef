"""Policy-independent safety layer (sonobot.control.safety)."""

import numpy as np
import pytest

from sonobot.control import SafetyConfig, SafetyMonitor, SafetyReason, clamp_step, validate_action

DT = 1.0 / 240.0
INSIDE = np.array([0.33, 0.0, 0.05])  # a probe position inside the default workspace (m)


def test_validate_action_clips_and_copies():
    a = np.array([-20.0, 3.0, 15.5])
    out = validate_action(a, -15.0, 15.0)
    np.testing.assert_array_equal(out, (-15.0, 3.0, 15.0))
    assert out.dtype == np.float64 and out is not a
    np.testing.assert_array_equal(a, (-20.0, 3.0, 15.5))  # the input is untouched
    np.testing.assert_array_equal(validate_action([1, 2, 3], np.zeros(3), np.full(3, 2.0)), (1, 2, 2))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_validate_action_refuses_non_finite(bad):
    with pytest.raises(ValueError, match="non-finite action .* refused, robot not moved"):
        validate_action([0.0, bad, 1.0], -15.0, 15.0)


def test_validate_action_refuses_wrong_shape_or_type_or_bounds():
    low, high = np.full(3, -15.0), np.full(3, 15.0)
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        validate_action([1.0, 2.0], low, high)
    with pytest.raises(ValueError, match="numeric"):
        validate_action(["a", "b", "c"], low, high)
    with pytest.raises(ValueError, match="low <= high"):
        validate_action([0.0, 0.0, 0.0], high, low)


def test_no_event_inside_limits():
    m = SafetyMonitor()
    assert m.check((0.0, 0.0, -15.0), INSIDE) is None
    assert m.check((0.0, 0.0, -20.0), INSIDE) is None  # exactly at the limit is allowed
    assert not m.tripped and not m.retracting and not m.done_retracting
    np.testing.assert_array_equal(m.retract_velocity(), np.zeros(3))


def test_force_limit_trips_and_latches_a_full_retraction():
    cfg = SafetyConfig()
    m = SafetyMonitor(cfg)
    event = m.check((12.0, 0.0, -18.0), INSIDE)  # |F| = 21.6 N
    assert event is not None and event.reason is SafetyReason.FORCE_LIMIT
    assert event.reason == "force_limit" and "21.6 N" in event.message and "20 N" in event.message
    assert event.force == (12.0, 0.0, -18.0) and event.position == tuple(INSIDE)
    assert m.tripped and m.retracting and m.event is event
    position = INSIDE.copy()
    steps = 0
    while m.retracting:
        v = m.retract_velocity()
        np.testing.assert_array_equal(v, (0.0, 0.0, cfg.retract_speed))
        position = position + v * DT
        assert m.check((0.0, 0.0, -30.0), position) is None  # no new event while latched
        steps += 1
        assert steps < 10_000
    assert m.done_retracting and m.tripped
    assert position[2] - INSIDE[2] == pytest.approx(cfg.retract_distance, abs=cfg.retract_speed * DT)
    np.testing.assert_array_equal(m.retract_velocity(), np.zeros(3))
    m.reset()
    assert not m.tripped and m.event is None and m.check((0, 0, -5.0), INSIDE) is None


@pytest.mark.parametrize(
    "position",
    [(0.33, 0.0, -0.01), (0.6, 0.0, 0.05), (0.33, -0.3, 0.05), (0.1, 0.0, 0.05)],
)
def test_leaving_the_workspace_trips(position):
    m = SafetyMonitor()
    event = m.check(np.zeros(3), position)
    assert event is not None and event.reason is SafetyReason.WORKSPACE
    assert "workspace" in event.message and m.retracting


def test_trip_at_the_workspace_ceiling_needs_no_retraction():
    m = SafetyMonitor()
    event = m.check(np.zeros(3), (0.33, 0.0, 0.31))
    assert event.reason is SafetyReason.WORKSPACE
    assert m.done_retracting and not m.retracting


def test_zero_retract_distance_finishes_at_once():
    m = SafetyMonitor(SafetyConfig(retract_distance=0.0))
    assert m.check((0.0, 0.0, -25.0), INSIDE) is not None
    assert m.done_retracting


def test_check_refuses_non_finite_measurements():
    m = SafetyMonitor()
    with pytest.raises(ValueError, match="force_world"):
        m.check((0.0, np.nan, 0.0), INSIDE)
    with pytest.raises(ValueError, match="probe_position"):
        m.check(np.zeros(3), (0.0, 0.0))


def test_clamp_step_bounds_each_displacement():
    max_step = 0.03 * DT
    long = np.array([0.01, -0.02, 0.02])
    out = clamp_step(long, DT, 0.03)
    assert np.linalg.norm(out) == pytest.approx(max_step)
    np.testing.assert_allclose(out / np.linalg.norm(out), long / np.linalg.norm(long))
    short = np.array([1e-5, 0.0, -2e-5])
    np.testing.assert_array_equal(clamp_step(short, DT, 0.03), short)
    np.testing.assert_allclose(SafetyMonitor().clamp_step(long, DT), out)
    with pytest.raises(ValueError, match="dt"):
        clamp_step(long, 0.0, 0.03)
    with pytest.raises(ValueError, match="delta"):
        clamp_step((np.inf, 0, 0), DT, 0.03)


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("force_limit", {"force_limit": 0.0}),
        ("max_speed", {"max_speed": np.nan}),
        ("retract_distance", {"retract_distance": -0.01}),
        ("retract_speed", {"retract_speed": 0.0}),
        ("workspace_high", {"workspace_low": (0.0, 0.0, 0.0), "workspace_high": (1.0, 1.0, 0.0)}),
        ("workspace_low", {"workspace_low": (0.0, 0.0)}),
    ],
)
def test_invalid_config_raises_value_error_naming_the_field(field, kwargs):
    with pytest.raises(ValueError, match=field):
        SafetyConfig(**kwargs)
