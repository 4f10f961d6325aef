"""Input checks shared by the control modules (private).

Every public function of :mod:`sonobot.control` refuses bad input with a
``ValueError`` that names the offending field and the allowed range; these
helpers keep the wording identical across modules.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def finite_array(value: object, name: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """Return ``value`` as a float64 array, refusing non-finite entries or a wrong shape.

    Args:
        value: anything ``np.asarray`` accepts.
        name: field name used in the error message.
        shape: required shape, or ``None`` for any shape.

    Raises:
        ValueError: if the shape differs from ``shape`` or any entry is NaN/inf.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {value!r}") from exc
    if shape is not None and arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def finite_scalar(value: object, name: str, *, low: float = -np.inf, strict: bool = False) -> float:
    """Return ``value`` as a float that is finite and ``> low`` (``strict``) or ``>= low``.

    Raises:
        ValueError: naming ``name`` and the allowed range.
    """
    x = float(finite_array(value, name, shape=()))
    if (strict and not x > low) or (not strict and not x >= low):
        bound = "> " if strict else ">= "
        raise ValueError(f"{name} must be finite and {bound}{low}, got {x}")
    return x


def float_tuple(
    value: Sequence[float] | np.ndarray,
    name: str,
    length: int,
    *,
    low: float = -np.inf,
    strict: bool = False,
) -> tuple[float, ...]:
    """Validate a fixed-length vector field of a config dataclass and return it as a tuple.

    Each element must be finite and ``> low`` (``strict``) or ``>= low``.

    Raises:
        ValueError: naming ``name``, its required length and the allowed range.
    """
    arr = finite_array(value, name, shape=(length,))
    ok = arr > low if strict else arr >= low
    if not ok.all():
        bound = "> " if strict else ">= "
        raise ValueError(f"every element of {name} must be {bound}{low}, got {arr.tolist()}")
    return tuple(float(x) for x in arr)


def clamp_norm(vector: np.ndarray, max_norm: float) -> tuple[np.ndarray, bool]:
    """Scale ``vector`` down so that its Euclidean norm is at most ``max_norm``.

    The direction is kept. Returns the (possibly new) vector and whether it was scaled.
    """
    norm = math.sqrt(float(vector @ vector))  # = np.linalg.norm for a real vector, without its overhead
    if norm <= max_norm:
        return vector, False
    return vector * (max_norm / norm), True


def in_range(value: object, name: str, low: float, high: float) -> float:
    """Return ``value`` as a float, refusing anything but a finite real number in [low, high].

    Raises:
        ValueError: naming ``name`` and the allowed range.
    """
    if not (isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value) and low <= value <= high):
        raise ValueError(f"{name} must be in [{low}, {high}], got {value!r}")
    return float(value)
