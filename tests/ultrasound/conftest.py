"""Shared helpers: simulators are cached per (phantom, seed) because building one costs ~20 ms."""

from functools import lru_cache

import numpy as np
import pytest

from sonobot.sim.phantoms import get_phantom
from sonobot.ultrasound import TEMPLATE_FORCE_N, UltrasoundSimulator, probe_pose_on_surface


@lru_cache(maxsize=None)
def simulator(phantom: str, seed: int = 0) -> UltrasoundSimulator:
    return UltrasoundSimulator(phantom, seed=seed)


def pressed_pose(phantom: str, dx: float = 0.0, dy: float = 0.0, force: float = TEMPLATE_FORCE_N, yaw: float = 0.0):
    """Vertical probe above the target shifted by (dx, dy) m, pressed in by force / stiffness."""
    spec = get_phantom(phantom)
    c = spec.target_center
    return probe_pose_on_surface(spec, c[0] + dx, c[1] + dy, yaw=yaw, indent_m=force / spec.stiffness_n_per_m)


FULL = np.ones(16, dtype=bool)


@pytest.fixture
def sim1() -> UltrasoundSimulator:
    return simulator("phantom1")
