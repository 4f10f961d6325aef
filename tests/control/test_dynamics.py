"""Computed-torque PD law of Eq. 12-13 and the UR3 joint limits."""

import math

import numpy as np
import pytest

from sonobot.control import UR3_LIMITS, JointLimits, PDGains, computed_torque

DT = 1.0 / 240.0
INERTIA = np.array([0.12, 0.10, 0.05, 0.010, 0.008, 0.004])  # kg*m^2, a diagonal stand-in arm
FRICTION = np.array([0.3, 0.3, 0.2, 0.05, 0.05, 0.02])  # N*m*s/rad
GRAVITY = np.array([0.0, 6.0, 3.0, 0.4, 0.0, 0.0])  # N*m amplitude of G(q) = GRAVITY * cos(q)


def fake_inverse_dynamics(q, qd, qdd):
    """ID of the stand-in arm: D qdd + C qd + G(q) with constant diagonal D."""
    return INERTIA * qdd + FRICTION * qd + GRAVITY * np.cos(q)


def simulate(q0, target, n_steps, qd0=np.zeros(6)):
    """Integrate the stand-in arm under computed torque (semi-implicit Euler at 240 Hz).

    ``target(t) -> (q_des, qd_des, qdd_des)``. Returns joint angles per step and clamp flags.
    """
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    qs, flags = [], []
    for n in range(n_steps):
        q_des, qd_des, qdd_des = target(n * DT)
        tau, clamped = computed_torque(q, qd, q_des, qd_des, qdd_des, fake_inverse_dynamics)
        qdd = (tau - FRICTION * qd - GRAVITY * np.cos(q)) / INERTIA  # forward dynamics of the same arm
        qd = qd + DT * qdd
        q = q + DT * qd
        qs.append(q.copy())
        flags.append(clamped)
    return np.array(qs), np.array(flags)


def test_closed_loop_converges_to_a_fixed_target():
    q_des = np.array([0.3, -1.2, 1.1, -1.4, -1.5, 0.2])
    q0 = q_des + np.array([0.1, -0.1, 0.08, -0.05, 0.1, -0.1])
    qs, flags = simulate(q0, lambda t: (q_des, np.zeros(6), np.zeros(6)), n_steps=480)
    assert not flags.any()
    np.testing.assert_allclose(qs[-1], q_des, atol=1e-9)
    # Critically damped (kp = 400, kd = 40): the error decays without changing sign.
    err = qs - q_des
    assert np.all(err * (q0 - q_des) >= -1e-12)


def test_closed_loop_tracks_a_moving_target_with_feedforward():
    amp, w = 0.4, 2.0
    base = np.array([0.0, -1.5, 1.5, -1.5, -1.5, 0.0])

    def target(t):
        s, c = math.sin(w * t), math.cos(w * t)
        return base + amp * s, np.full(6, amp * w * c), np.full(6, -amp * w * w * s)

    q0, qd0, _ = target(0.0)
    qs, flags = simulate(q0, target, n_steps=720, qd0=qd0)
    assert not flags.any()
    t = DT * np.arange(1, 721)
    expected = base + amp * np.sin(w * t)[:, None]
    assert np.abs(qs - expected).max() < 1e-3  # only the Euler integration error remains (~3e-4)


def test_saturated_loop_still_converges():
    q_des = np.zeros(6)
    qs, flags = simulate(np.full(6, 1.5), lambda t: (q_des, np.zeros(6), np.zeros(6)), n_steps=1200)
    assert flags[0]  # a large error asks for more torque than the joints have
    assert not flags[-1]
    np.testing.assert_allclose(qs[-1], q_des, atol=1e-6)


def test_torque_value_and_clamping():
    q = np.zeros(6)
    q_des = np.full(6, 0.01)

    def unit_inertia(q, qd, qdd):
        return qdd.copy()

    tau, clamped = computed_torque(q, np.zeros(6), q_des, np.zeros(6), np.zeros(6), unit_inertia)
    np.testing.assert_allclose(tau, 400.0 * 0.01)  # kp (q_des - q) through a unit inertia
    assert clamped is False
    # kp * (-1 rad) + kd * (1 rad/s) = -360 N*m asked of every joint: clamped to -limit.
    tau, clamped = computed_torque(q, np.zeros(6), np.full(6, -1.0), np.ones(6), np.zeros(6), unit_inertia)
    np.testing.assert_allclose(tau, -np.asarray(UR3_LIMITS.torque))
    assert clamped is True
    assert np.all(np.abs(tau) <= UR3_LIMITS.torque)


def test_invalid_input_raises_value_error():
    z = np.zeros(6)
    with pytest.raises(ValueError, match="q must be finite"):
        computed_torque(np.full(6, np.nan), z, z, z, z, fake_inverse_dynamics)
    with pytest.raises(ValueError, match="qdd_des must have shape"):
        computed_torque(z, z, z, z, np.zeros(5), fake_inverse_dynamics)
    with pytest.raises(ValueError, match="inverse_dynamics must return"):
        computed_torque(z, z, z, z, z, lambda q, qd, qdd: np.zeros(3))
    with pytest.raises(ValueError, match="inverse_dynamics must return"):
        computed_torque(z, z, z, z, z, lambda q, qd, qdd: np.full(6, np.inf))
    with pytest.raises(ValueError, match="torque_limits"):
        computed_torque(z, z, z, z, z, fake_inverse_dynamics, torque_limits=(0.0,) * 6)


def test_pd_gains_defaults_and_validation():
    g = PDGains()
    np.testing.assert_allclose(g.natural_frequency, 20.0)
    np.testing.assert_allclose(g.damping_ratio, 1.0)
    g10 = PDGains.critically_damped(10.0)
    assert g10.kp == (100.0,) * 6 and g10.kd == (20.0,) * 6
    with pytest.raises(ValueError, match="kp"):
        PDGains(kp=(-1.0,) * 6)
    with pytest.raises(ValueError, match="kd"):
        PDGains(kd=(1.0,) * 5)
    with pytest.raises(ValueError, match="natural_frequency"):
        PDGains.critically_damped(0.0)


def test_ur3_joint_limits():
    two_pi = 2 * math.pi
    assert UR3_LIMITS.position_upper == (two_pi, two_pi, math.pi, two_pi, two_pi, two_pi)
    assert UR3_LIMITS.position_lower == tuple(-x for x in UR3_LIMITS.position_upper)
    assert UR3_LIMITS.velocity == (math.pi, math.pi, math.pi, two_pi, two_pi, two_pi)
    assert UR3_LIMITS.torque == (56.0, 56.0, 28.0, 12.0, 12.0, 12.0)
    assert UR3_LIMITS.within_position(np.zeros(6))
    assert not UR3_LIMITS.within_position(np.array([0, 0, 3.2, 0, 0, 0]))
    with pytest.raises(ValueError, match="position_upper must exceed position_lower"):
        JointLimits(position_lower=(1.0,) * 6, position_upper=(0.0,) * 6)
    with pytest.raises(ValueError, match="torque"):
        JointLimits(torque=(56.0, 56.0, 28.0, 12.0, 12.0, -1.0))
