"""The desired contact force in the surface's frame (an F2D option beyond the paper), pure numpy.

The paper's F2D law (Eq. 10) compares the desired force ``F_c`` with the measured one axis by
axis in the world frame: the z command is the press and x, y push the probe along the table.
On a slope that mixes the two. Pressed with ``|F_z|`` onto a surface tilted by θ, the probe
pushes the tissue with a normal force ``|F_z| / cos θ``, whose horizontal part
``|F_z| tan θ`` the lateral loop reads as lateral force already applied: uphill the lateral
error shrinks to ``F_x - |F_z| tan θ``, so at θ = 45° a 15 N press stalls a probe whose
lateral command is at the 15 N bound. On the dome (phantom 3, a sphere of 72 mm radius) the
probe meets flanks of 30-50° and, pressed there, cannot climb to the lesion near the top
(docs/results.md, "The far misses").

:func:`surface_command` rotates the command so that its z axis lies along the contact
normal: the press acts along the normal and x, y along the tangent plane. The normal is
estimated from the measured force itself (with couplant the friction is small, μ ≈ 0.08,
so the contact force lies within atan μ ≈ 5° of the normal): no model of the surface is
needed. On a flat surface the rotation is the identity up to that friction tilt. Below
``min_force`` there is no contact to read, and the command is returned as it is; between
``min_force`` and twice that the estimated normal is blended with the vertical, so the
rotation grows continuously from the identity.

Sign convention as in :mod:`sonobot.control.admittance`: forces are those the probe applies
ON the environment, so pressing down on a flat surface measures ``F_z < 0`` and the
outward surface normal is ``-F_meas / |F_meas|``.

>>> import numpy as np
>>> c = surface_command(np.array([15.0, 0.0, -15.0]), np.array([0.0, 0.0, -15.0]))
>>> np.allclose(c, [15.0, 0.0, -15.0])
True
"""

from __future__ import annotations

import math

import numpy as np

from sonobot.control._validate import finite_array, finite_scalar

FORCE_FRAMES: tuple[str, ...] = ("world", "surface")
"""Frames of the desired force: "world" (the paper's Eq. 10) or "surface" (:func:`surface_command`)."""
DEFAULT_MIN_FORCE = 2.0
"""Contact force (N) below which the measured direction is not trusted (no rotation)."""
DEFAULT_MAX_TILT_DEG = 60.0
"""Largest tilt (degrees) of the estimated normal from the vertical."""


def surface_normal(measured: np.ndarray, min_force: float = DEFAULT_MIN_FORCE, max_tilt_deg: float = DEFAULT_MAX_TILT_DEG) -> np.ndarray:
    """The outward surface normal (unit, world frame) estimated from the measured contact force.

    ``(0, 0, 1)`` when ``|measured| < min_force`` or when the measured force does not press
    into the surface (``measured[2] >= 0``); otherwise ``-measured / |measured|``, blended
    with the vertical by ``w = min(1, |measured| / min_force - 1)`` and tilted at most
    ``max_tilt_deg`` from it.

    Raises:
        ValueError: if `measured` is not a finite 3-vector, `min_force` not > 0 or
            `max_tilt_deg` not in [0, 89].
    """
    f = finite_array(measured, "measured", (3,))
    min_force = finite_scalar(min_force, "min_force", low=0.0, strict=True)
    max_tilt_deg = finite_scalar(max_tilt_deg, "max_tilt_deg", low=0.0)
    if max_tilt_deg > 89.0:
        raise ValueError(f"max_tilt_deg must be in [0, 89] degrees, got {max_tilt_deg!r}")
    return _normal(float(f[0]), float(f[1]), float(f[2]), min_force, math.radians(max_tilt_deg))


def surface_command(
    command: np.ndarray, measured: np.ndarray, min_force: float = DEFAULT_MIN_FORCE, max_tilt_deg: float = DEFAULT_MAX_TILT_DEG
) -> np.ndarray:
    """`command` (N, world frame: x, y along the table, z the press) rotated into the surface frame.

    The rotation is the smallest one taking the world z axis to :func:`surface_normal`
    of `measured`: the component of the result along the normal equals ``command[2]``, and
    its tangential part has the length of ``command[:2]``. The norm is kept.

    Raises:
        ValueError: as :func:`surface_normal`, or if `command` is not a finite 3-vector.
    """
    c = finite_array(command, "command", (3,))
    n = surface_normal(measured, min_force, max_tilt_deg)
    return _rotate(c, n)


def surface_command_unchecked(command: np.ndarray, measured: np.ndarray, min_force: float, max_tilt: float) -> np.ndarray:
    """:func:`surface_command` without input checks, for the control loop: float64 (3,) arrays,
    ``min_force`` > 0 in N and ``max_tilt`` in radians."""
    return _rotate(command, _normal(float(measured[0]), float(measured[1]), float(measured[2]), min_force, max_tilt))


def _normal(fx: float, fy: float, fz: float, min_force: float, max_tilt: float) -> np.ndarray:
    magnitude = math.sqrt(fx * fx + fy * fy + fz * fz)
    if magnitude < min_force or fz >= 0.0:
        return np.array([0.0, 0.0, 1.0])
    w = min(1.0, magnitude / min_force - 1.0)
    nx, ny, nz = -fx / magnitude * w, -fy / magnitude * w, -fz / magnitude * w + (1.0 - w)
    horizontal = math.hypot(nx, ny)
    if horizontal == 0.0:
        return np.array([0.0, 0.0, 1.0])
    tilt = min(math.atan2(horizontal, nz), max_tilt)
    s = math.sin(tilt) / horizontal
    return np.array([nx * s, ny * s, math.cos(tilt)])


def _rotate(c: np.ndarray, n: np.ndarray) -> np.ndarray:
    """R c for the smallest rotation R with R e_z = n (n a unit vector with n_z > 0)."""
    nx, ny, nz = float(n[0]), float(n[1]), float(n[2])
    k = 1.0 / (1.0 + nz)
    cx, cy, cz = float(c[0]), float(c[1]), float(c[2])
    return np.array(
        [
            (1.0 - nx * nx * k) * cx - nx * ny * k * cy + nx * cz,
            -nx * ny * k * cx + (1.0 - ny * ny * k) * cy + ny * cz,
            -nx * cx - ny * cy + nz * cz,
        ]
    )
