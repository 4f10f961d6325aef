"""Cartesian admittance filter of the F2D controller (paper Section II-C, Eq. 10), pure numpy.

The agent's action is a desired contact force ``F_c`` (N, world frame, each axis in
[-15, 15] in the paper). Per axis, the filter integrates

    M x'' + B x' + K x = F_c - F_meas                                   (Eq. 10)

where ``x`` is the position correction (m, world frame) added to the reference probe
position, and ``F_meas`` the measured contact force. Eq. 10 of the paper writes the same
law in terms of ``x_des - x``; here ``x`` is directly the correction ``x_c``.

Sign convention: every force is the force the probe applies ON the environment. In free
space ``F_meas = 0`` and the probe is pulled along ``F_c`` (the paper's "invisible hand")
at the steady speed ``F_c / B``. Pressing down on tissue (``F_c[2] < 0``) makes the
measured force negative as well, ``F_meas[2] ~ k_env * (z - z_surface) < 0``, and the
loop drives ``F_meas -> F_c``.

Tuned defaults (``AdmittanceParams()``), for tissue of stiffness k_env in 1000-6000 N/m
and a 240 Hz update:

* ``K = 0``: with no spring the filter integrates the force error, so free space gives
  pure "invisible hand" motion at ``v = e / B`` and contact settles with zero
  steady-state force error (any K > 0 would leave an error ``F_c * K / (K + k_env)``
  and pull the probe back towards the reference in free space).
* ``B = 500 N*s/m``: the free-space speed for the paper's largest per-axis action
  (15 N) is then exactly 15 / 500 = 0.03 m/s, the paper's 3 cm/s. The response is thus
  linear (the speed clamp idle) over the per-axis action range, and the clamp only acts
  on diagonal actions (|F_c| up to 15*sqrt(3) N). In contact the closed loop is
  ``M s^2 + B s + k_env = 0``; critical damping at the stiffest surface needs
  ``B >= 2 sqrt(M k_env_max) = 2 sqrt(1 * 6000) = 155``, so B = 500 gives damping ratio
  zeta = B / (2 sqrt(M k_env)) = 3.2 (6000 N/m) to 7.9 (1000 N/m): no overshoot, force
  time constant ~ B / k_env = 0.08-0.5 s. A smaller B would not settle faster on soft
  tissue anyway: reaching 15 N on 1000 N/m takes 15 mm of travel, i.e. >= 0.5 s at
  3 cm/s.
* ``M = 1 kg``: velocity time constant M / B = 2 ms, below the 4.2 ms step, so the filter
  reacts within one update. The discrete loop (exact filter, force read once per step)
  has poles 0.99 / 0.13 at 1000 N/m and 0.95 / 0.15 at 6000 N/m (slow pole ~
  1 - k_env dt / B): real and positive, so the force response is monotone; they stay
  real up to k_env ~ 3.9e4 N/m, a 6x margin (checked in tests/control/test_admittance.py).
* ``max_speed = 0.03 m/s``: the paper's probe speed limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonobot.control._validate import clamp_norm, finite_array, finite_scalar, float_tuple

Vector3 = tuple[float, float, float]

# Below these dimensionless values the closed-form input gain is evaluated with a form
# that avoids cancellation (see `_axis_zoh`).
_SMALL_STIFFNESS = 1e-8  # K dt^2 / M
_SMALL_DAMPING = 1e-8  # B dt / M


@dataclass(frozen=True)
class AdmittanceParams:
    """Diagonal admittance parameters (M, B, K of Eq. 10) and the probe speed limit."""

    mass: Vector3 = (1.0, 1.0, 1.0)
    """Virtual mass M (kg) per world axis (x, y, z), > 0."""

    damping: Vector3 = (500.0, 500.0, 500.0)
    """Virtual damping B (N*s/m) per world axis, >= 0. Free-space speed is force / B."""

    stiffness: Vector3 = (0.0, 0.0, 0.0)
    """Virtual stiffness K (N/m) per world axis, >= 0. 0 gives zero steady-state force error."""

    max_speed: float = 0.03
    """Largest speed (m/s) of the position correction, > 0 (paper: 3 cm/s)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", float_tuple(self.mass, "mass", 3, low=0.0, strict=True))
        object.__setattr__(self, "damping", float_tuple(self.damping, "damping", 3, low=0.0))
        object.__setattr__(self, "stiffness", float_tuple(self.stiffness, "stiffness", 3, low=0.0))
        object.__setattr__(self, "max_speed", finite_scalar(self.max_speed, "max_speed", low=0.0, strict=True))


def _axis_zoh(m: float, b: float, k: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization of ``m x'' + b x' + k x = u`` over ``dt``.

    Returns ``(Phi, Gamma)`` with ``[x, v]_{n+1} = Phi @ [x, v]_n + Gamma * u_n``.
    Closed form: with sigma = b / 2m, w2 = k / m and discriminant sigma^2 - w2,
    ``exp(A t) = c(t) I + s(t) (A + sigma I)`` where ``s(t) = e^{-sigma t} sinh(r t) / r``
    (overdamped, r^2 = sigma^2 - w2), ``e^{-sigma t} sin(r t) / r`` (underdamped,
    r^2 = w2 - sigma^2) or ``t e^{-sigma t}`` (critical), and ``c`` likewise with cosh / cos / 1.
    """
    sigma = b / (2.0 * m)
    w2 = k / m
    disc = sigma * sigma - w2
    if disc > 0.0:
        r = math.sqrt(disc)
        slow, fast = math.exp((r - sigma) * dt), math.exp(-(r + sigma) * dt)
        ec = 0.5 * (slow + fast)
        es = fast * math.expm1(2.0 * r * dt) / (2.0 * r)
    elif disc < 0.0:
        r = math.sqrt(-disc)
        decay = math.exp(-sigma * dt)
        ec = decay * math.cos(r * dt)
        es = decay * math.sin(r * dt) / r
    else:
        ec = math.exp(-sigma * dt)
        es = dt * ec
    phi = np.array([[ec + sigma * es, es], [-w2 * es, ec - sigma * es]])
    # Position gain = integral of the velocity impulse response s(t) / m over [0, dt].
    if w2 * dt * dt > _SMALL_STIFFNESS:
        gain_x = (1.0 - phi[0, 0]) / k
    elif b * dt / m > _SMALL_DAMPING:  # K ~ 0: x gains (dt - s(dt)) / b
        gain_x = (dt - es) / b
    else:  # K ~ 0, B ~ 0: a free mass
        gain_x = dt * dt / (2.0 * m) * (1.0 - b * dt / (3.0 * m))
    return phi, np.array([gain_x, es / m])


def discretize(params: AdmittanceParams, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretization of the three axes of Eq. 10 over a step ``dt`` (s).

    Returns ``(Phi, Gamma)`` of shapes (3, 2, 2) and (3, 2): per axis,
    ``[x, xdot]_{n+1} = Phi[i] @ [x, xdot]_n + Gamma[i] * force_error_n`` (m, m/s, N),
    exact when the force error is constant over the step (speed clamp aside).
    """
    dt = finite_scalar(dt, "dt", low=0.0, strict=True)
    parts = [_axis_zoh(m, b, k, dt) for m, b, k in zip(params.mass, params.damping, params.stiffness)]
    return np.stack([p for p, _ in parts]), np.stack([g for _, g in parts])


class Admittance:
    """Stateful admittance filter: force error in, position correction out (Eq. 10).

    State: position correction ``x`` (m, world frame) and its rate ``xdot`` (m/s). Each
    :meth:`step` advances the exact solution of ``M x'' + B x' + K x = F_c - F_meas`` with
    the force error held constant over ``dt``, then enforces the speed limit: if
    ``|xdot|`` exceeds ``max_speed`` it is scaled down to ``max_speed`` (direction kept),
    and if the step moved ``x`` by more than ``max_speed * dt`` the displacement is
    scaled down likewise. The clamp changes the state (it is a saturation, not a
    display limit): the next step starts from the clamped values, and
    :attr:`saturated` tells whether the last step was clamped.

    Example:
        >>> f = Admittance()
        >>> x, xdot = f.step([0.0, 0.0, -10.0], dt=1 / 240)  # free space: pulled down
        >>> bool(xdot[2] < 0.0)
        True
    """

    def __init__(self, params: AdmittanceParams | None = None) -> None:
        self.params = params if params is not None else AdmittanceParams()
        self._cache: dict[float, tuple[np.ndarray, ...]] = {}
        self.reset()

    def reset(self, x: np.ndarray | None = None, xdot: np.ndarray | None = None) -> None:
        """Set the state: correction ``x`` (m) and rate ``xdot`` (m/s), world frame; zero by default."""
        self._x = np.zeros(3) if x is None else finite_array(x, "x", (3,)).copy()
        self._xdot = np.zeros(3) if xdot is None else finite_array(xdot, "xdot", (3,)).copy()
        self.saturated = False

    @property
    def x(self) -> np.ndarray:
        """Position correction (x, y, z) in metres, world frame (a copy)."""
        return self._x.copy()

    @property
    def xdot(self) -> np.ndarray:
        """Rate of the position correction (m/s), world frame (a copy)."""
        return self._xdot.copy()

    def step(self, force_error: np.ndarray, dt: float, validate: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Advance the filter by ``dt`` seconds.

        Args:
            force_error: ``F_c - F_meas`` (N), shape (3,), world frame; forces are those the
                probe applies on the environment.
            dt: step (s), > 0, e.g. 1/240.
            validate: check the inputs (default); the control loop passes False for its
                own float64 arrays (hot path).

        Returns:
            ``(x, xdot)``: the new position correction (m) and its rate (m/s), world frame.

        Raises:
            ValueError: if ``force_error`` is not a finite 3-vector or ``dt`` is not > 0.
        """
        if validate:
            force_error = finite_array(force_error, "force_error", (3,))
            dt = finite_scalar(dt, "dt", low=0.0, strict=True)
        self.advance(force_error, dt)
        return self.x, self.xdot

    def _coefficients(self, dt: float) -> tuple[np.ndarray, ...]:
        """Per-axis (3,) coefficient vectors Phi00, Phi01, Gamma0, Phi10, Phi11, Gamma1 of
        :func:`discretize` over `dt` (s), cached per dt: x_new = Phi00 x + Phi01 xdot + Gamma0 e,
        xdot_new = Phi10 x + Phi11 xdot + Gamma1 e, before the speed clamp."""
        coeffs = self._cache.get(dt)
        if coeffs is None:
            phi, gamma = discretize(self.params, dt)
            # contiguous (the same values as the slices of phi, gamma)
            coeffs = self._cache[dt] = tuple(np.ascontiguousarray(c) for c in (phi[:, 0, 0], phi[:, 0, 1], gamma[:, 0], phi[:, 1, 0], phi[:, 1, 1], gamma[:, 1]))
        return coeffs

    def advance(self, force_error: np.ndarray, dt: float) -> np.ndarray:
        """:meth:`step` without input checks, for the control loop (a float64 (3,) force
        error in N, dt > 0 in s): returns the new position correction (m) itself, not a
        copy (the filter never modifies it in place; the caller must not either)."""
        p00, p01, g0, p10, p11, g1 = self._coefficients(dt)
        x_old, v_old, e = self._x, self._xdot, force_error
        x_new = p00 * x_old + p01 * v_old + g0 * e
        v_new = p10 * x_old + p11 * v_old + g1 * e
        limit = self.params.max_speed
        v_new, v_clamped = clamp_norm(v_new, limit)
        dx, x_clamped = clamp_norm(x_new - x_old, limit * dt)
        self._x, self._xdot = x_old + dx, v_new
        self.saturated = v_clamped or x_clamped
        return self._x
