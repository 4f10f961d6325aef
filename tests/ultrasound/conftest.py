"""Shared helpers: simulators are cached per (phantom, seed) because building one costs ~20 ms."""

from functools import lru_cache

import numpy as np
import pytest

from sonobot.ultrasound import UltrasoundSimulator


@lru_cache(maxsize=None)
def simulator(phantom: str, seed: int = 0) -> UltrasoundSimulator:
    return UltrasoundSimulator(phantom, seed=seed)


FULL = np.ones(16, dtype=bool)


@pytest.fixture
def sim1() -> UltrasoundSimulator:
    return simulator("phantom1")
