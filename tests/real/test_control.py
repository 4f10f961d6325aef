"""The real loop's velocity laws and safety bound, without a simulator."""

import numpy as np
import pytest

from sonobot.control.safety import SafetyConfig
from sonobot.real.control import REAL_MAX_SPEED, D2FVelocity, F2DVelocity, LoopConfig, safe_velocity


def test_f2d_free_space_is_the_invisible_hand():
    law = F2DVelocity(LoopConfig())
    law.reset(np.zeros(3))
    for _ in range(50):
        v = law.velocity(np.array([5.0, 0.0, 0.0]), np.zeros(3))
    assert v[0] == pytest.approx(5.0 / 500.0, rel=1e-3)  # F / B laterally
    assert abs(v[1]) < 1e-12 and abs(v[2]) < 1e-12


def test_f2d_speed_is_bounded():
    law = F2DVelocity(LoopConfig())
    law.reset(np.zeros(3))
    for _ in range(50):
        v = law.velocity(np.array([15.0, 15.0, -15.0]), np.zeros(3))
    assert np.linalg.norm(v) <= REAL_MAX_SPEED + 1e-12


def test_f2d_holds_the_force_on_a_spring_with_a_one_cycle_delay():
    """A 3 N/mm surface, the velocity applied one cycle late: the force settles on the target, no oscillation."""
    cfg = LoopConfig()
    law, dt, k = F2DVelocity(cfg), cfg.period, 3000.0
    law.reset(np.zeros(3))
    z, pending, trace = 0.002, 0.0, []  # 2 mm above the surface at z = 0
    for _ in range(1500):
        force = np.array([0.0, 0.0, -k * max(0.0, -z)])
        v = law.velocity(np.array([0.0, 0.0, -12.0]), force)
        z += pending * dt
        pending = v[2]
        trace.append(-force[2])
    trace = np.asarray(trace)
    assert abs(trace[-125:].mean() - 12.0) < 0.05
    assert trace.max() < 14.0  # bounded overshoot


def test_d2f_spreads_the_increment_over_the_agent_period():
    cfg = LoopConfig(action_mode="position")
    v = D2FVelocity(cfg).velocity(np.array([0.0, 0.001, 0.0]), np.zeros(3))
    assert v[1] == pytest.approx(0.001 * cfg.agent_hz)
    fast = D2FVelocity(cfg).velocity(np.array([0.0, 0.05, 0.0]), np.zeros(3))
    assert np.linalg.norm(fast) == pytest.approx(REAL_MAX_SPEED)


def test_safe_velocity_bounds_speed_and_stops_at_the_walls():
    s = SafetyConfig()
    v = safe_velocity(np.array([1.0, 0.0, 0.0]), np.array([0.3, 0.0, 0.1]), 0.008, s)
    assert np.linalg.norm(v) == pytest.approx(s.max_speed)
    # on the floor of the box: no further down, lateral motion kept
    v = safe_velocity(np.array([0.01, 0.0, -0.02]), np.array([0.3, 0.0, 0.0001]), 0.008, s)
    assert v[2] == 0.0 and v[0] == pytest.approx(0.01)
    # moving back in from outside is allowed
    v = safe_velocity(np.array([0.0, 0.0, 0.02]), np.array([0.3, 0.0, -0.001]), 0.008, s)
    assert v[2] > 0


@pytest.mark.parametrize("kwargs, word", [({"agent_hz": 10.0}, "agent_hz"), ({"rate_hz": 0.0}, "rate_hz"),
                                          ({"action_mode": "torque"}, "action_mode"), ({"max_force": float("nan")}, "max_force")])
def test_loop_config_refuses_bad_values(kwargs, word):
    with pytest.raises(ValueError, match=word):
        LoopConfig(**kwargs)
