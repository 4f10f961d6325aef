"""Admittance filter of Eq. 10 (sonobot.control.admittance)."""

import doctest
import itertools
import math

import numpy as np
import pytest

from sonobot.control import Admittance, AdmittanceParams, discretize
from sonobot.control import admittance as admittance_module

DT = 1.0 / 240.0
NO_CLAMP = 1e9  # max_speed (m/s) large enough to keep the speed clamp idle


def run_step_response(mass, damping, stiffness, force, n_steps=480, dt=DT):
    """Positions and velocities on z after each step of a constant force error (N)."""
    f = Admittance(AdmittanceParams((1.0, 1.0, mass), (1.0, 1.0, damping), (0.0, 0.0, stiffness), NO_CLAMP))
    out = np.array([f.step((0.0, 0.0, force), dt) for _ in range(n_steps)])
    t = dt * np.arange(1, n_steps + 1)
    return t, out[:, 0, 2], out[:, 1, 2]


def test_step_response_without_stiffness_is_exact():
    M, B, F = 2.0, 50.0, 10.0
    t, x, v = run_step_response(M, B, 0.0, F)
    np.testing.assert_allclose(x, F / B * (t - M / B * (1 - np.exp(-B * t / M))), rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, F / B * (1 - np.exp(-B * t / M)), rtol=0, atol=1e-12)


def test_step_response_of_a_free_mass_is_exact():
    t, x, v = run_step_response(2.0, 0.0, 0.0, 3.0)
    np.testing.assert_allclose(x, 3.0 * t**2 / (2 * 2.0), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(v, 3.0 * t / 2.0, rtol=1e-12, atol=1e-15)


def underdamped(t, M, B, K):
    wn, zeta = math.sqrt(K / M), B / (2 * math.sqrt(K * M))
    wd = wn * math.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))


def overdamped(t, M, B, K):
    r1, r2 = np.roots([M, B, K])
    return 1 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2)


def critical(t, M, B, K):
    wn = math.sqrt(K / M)
    return 1 - (1 + wn * t) * np.exp(-wn * t)


@pytest.mark.parametrize(
    ("M", "B", "K", "unit_response"),
    [
        (1.0, 4.0, 100.0, underdamped),  # zeta = 0.2
        (0.5, 80.0, 300.0, overdamped),  # zeta = 3.3
        (1.0, 20.0, 100.0, critical),  # zeta = 1
        (1.0, 20.0 + 1e-9, 100.0, critical),  # barely overdamped: same response
        (1.0, 20.0 - 1e-9, 100.0, critical),  # barely underdamped: same response
        (1.0, 500.0, 1e-9, lambda t, M, B, K: K / B * (t - M / B * (1 - np.exp(-B * t / M)))),  # K ~ 0
    ],
)
def test_step_response_with_stiffness_is_exact(M, B, K, unit_response):
    F = -12.0
    t, x, _ = run_step_response(M, B, K, F)
    np.testing.assert_allclose(x, F / K * unit_response(t, M, B, K), rtol=0, atol=1e-9)


def test_free_response_from_an_initial_velocity_is_exact():
    M, B = 1.0, 500.0
    f = Admittance(AdmittanceParams((M,) * 3, (B,) * 3, (0.0,) * 3, NO_CLAMP))
    v0 = np.array([0.02, -0.01, 0.005])
    f.reset(xdot=v0)
    for n in range(1, 50):
        x, v = f.step(np.zeros(3), DT)
        decay = math.exp(-B / M * n * DT)
        np.testing.assert_allclose(v, v0 * decay, rtol=1e-12, atol=1e-18)
        np.testing.assert_allclose(x, v0 * M / B * (1 - decay), rtol=1e-12, atol=1e-18)


def test_axes_are_independent():
    params = AdmittanceParams((1.0, 2.0, 3.0), (10.0, 0.0, 40.0), (0.0, 5.0, 200.0), NO_CLAMP)
    phi, gamma = discretize(params, DT)
    assert phi.shape == (3, 2, 2) and gamma.shape == (3, 2)
    for axis in range(3):
        single = AdmittanceParams(
            (params.mass[axis],) * 3, (params.damping[axis],) * 3, (params.stiffness[axis],) * 3, NO_CLAMP
        )
        phi_1, gamma_1 = discretize(single, DT)
        np.testing.assert_array_equal(phi[axis], phi_1[0])
        np.testing.assert_array_equal(gamma[axis], gamma_1[0])


def test_free_space_motion_follows_the_desired_force():
    f = Admittance()
    for _ in range(240):
        x, v = f.step((0.0, 0.0, -10.0), DT)  # F_meas = 0
    np.testing.assert_allclose(v, (0.0, 0.0, -10.0 / 500.0), atol=1e-12)  # v = e / B
    assert x[2] < 0.0 and x[0] == x[1] == 0.0


DIRECTIONS = [np.array(d, dtype=float) for d in itertools.product((-1, 0, 1), repeat=3) if any(d)]


@pytest.mark.parametrize("direction", DIRECTIONS, ids=lambda d: str(d.astype(int).tolist()))
def test_speed_clamp_is_never_exceeded(direction):
    f = Admittance()
    limit = f.params.max_speed
    single_axis = np.count_nonzero(direction) == 1
    x_prev = f.x
    for n in range(1, 241):
        x, v = f.step(15.0 * direction, DT)  # 15 N on every loaded axis
        assert np.linalg.norm(v) <= limit * (1 + 1e-12)
        assert np.linalg.norm(x - x_prev) <= limit * DT * (1 + 1e-12)
        x_prev = x
        if single_axis:
            # One axis at 15 N: the linear response itself, whose speed 15 / B = 0.03 m/s is
            # approached but not exceeded (the clamp acts at most at round-off level).
            linear = 15.0 / 500.0 * (1 - math.exp(-500.0 * n * DT)) * direction
            np.testing.assert_allclose(v, linear, rtol=0, atol=1e-15)
    if not single_axis:
        assert f.saturated  # diagonal actions ask for more than 3 cm/s and ride the clamp
    assert np.linalg.norm(v) == pytest.approx(limit, rel=1e-9)


def test_default_tuning_justification():
    p = AdmittanceParams()
    k_env_max = 6000.0
    assert p.stiffness == (0.0, 0.0, 0.0)
    assert all(b >= 2 * math.sqrt(m * k_env_max) for m, b in zip(p.mass, p.damping))  # >= critical damping
    assert all(15.0 / b <= p.max_speed + 1e-15 for b in p.damping)  # 15 N -> <= 3 cm/s
    assert p.max_speed == 0.03


@pytest.mark.parametrize("k_env", [1000.0, 3000.0, 6000.0])
@pytest.mark.parametrize("start_height", [0.0, 0.005])
def test_contact_force_converges_without_overshoot(k_env, start_height):
    """Closed loop with a soft surface at z = 0: F_meas = k_env * min(z, 0) (pushing down is negative)."""
    f = Admittance()
    f_c = np.array([0.0, 0.0, -10.0])
    z0 = start_height
    forces = []
    for _ in range(int(3.0 / DT)):
        z = z0 + f.x[2]
        f_meas = np.array([0.0, 0.0, k_env * min(z, 0.0)])  # read once per step
        forces.append(f_meas[2])
        f.step(f_c - f_meas, DT)
    forces = np.array(forces)
    assert forces.min() >= f_c[2] - 1e-9  # never presses harder than asked
    assert np.all(np.diff(forces) <= 1e-12)  # monotone approach
    assert forces[-1] == pytest.approx(f_c[2], abs=0.05)  # zero steady-state error (K = 0)


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("mass", {"mass": (1.0, 0.0, 1.0)}),
        ("mass", {"mass": (1.0, -1.0, 1.0)}),
        ("damping", {"damping": (1.0, -1.0, 1.0)}),
        ("stiffness", {"stiffness": (np.nan, 0.0, 0.0)}),
        ("stiffness", {"stiffness": (0.0, -5.0, 0.0)}),
        ("max_speed", {"max_speed": 0.0}),
        ("max_speed", {"max_speed": np.inf}),
        ("damping", {"damping": (1.0, 1.0)}),
    ],
)
def test_invalid_params_raise_value_error_naming_the_field(field, kwargs):
    with pytest.raises(ValueError, match=field):
        AdmittanceParams(**kwargs)


def test_invalid_step_input_raises_value_error():
    f = Admittance()
    with pytest.raises(ValueError, match="force_error"):
        f.step((0.0, np.nan, 0.0), DT)
    with pytest.raises(ValueError, match="force_error"):
        f.step((0.0, 0.0), DT)
    with pytest.raises(ValueError, match="dt"):
        f.step((0.0, 0.0, 1.0), 0.0)
    np.testing.assert_array_equal(f.x, np.zeros(3))  # refused steps leave the state alone


def test_reset_and_state_copies():
    f = Admittance()
    f.step((1.0, 2.0, 3.0), DT)
    x = f.x
    x[:] = 99.0
    assert not np.any(f.x == 99.0)
    f.reset()
    np.testing.assert_array_equal(f.x, np.zeros(3))
    np.testing.assert_array_equal(f.xdot, np.zeros(3))
    assert not f.saturated


def test_docstring_examples():
    assert doctest.testmod(admittance_module).failed == 0
