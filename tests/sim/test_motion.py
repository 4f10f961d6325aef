"""The phantom's motion model (sonobot.sim.motion), without a simulator."""

import math

import numpy as np
import pytest

from sonobot.sim.motion import MotionConfig, PhantomMotion

DT = 1 / 240


def trajectory(config: MotionConfig, seed: int, seconds: float = 20.0) -> np.ndarray:
    m = PhantomMotion(config, DT)
    m.reset(np.random.default_rng(seed))
    return np.array([m.step().copy() for _ in range(int(round(seconds / DT)))])


def test_same_seed_same_trajectory_and_seeds_differ():
    c = MotionConfig(kind="moving")
    a, b, other = trajectory(c, 3, 5.0), trajectory(c, 3, 5.0), trajectory(c, 4, 5.0)
    assert np.array_equal(a, b)
    assert not np.allclose(a, other)


def test_moving_phantom_never_jumps():
    """No physics step moves the phantom farther than the fastest shift by hand plus the drift:
    version 1 put it back on the drift boundary within one step after a shift that ended beyond
    it (9 mm median in 38% of 20-s episodes)."""
    c = MotionConfig(kind="moving")
    fastest = (math.pi / 2 * c.shift_distance[1] / c.shift_duration + c.drift_speed) * DT
    shifted = 0
    for seed in range(25):
        xy = trajectory(c, seed)[:, :2]
        steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        assert steps.max() <= fastest * 1.001, f"seed {seed}: {1e3 * steps.max():.2f} mm in one step"
        shifted += np.linalg.norm(xy, axis=1).max() > c.drift_radius + 1e-3
    assert shifted >= 3  # the case that used to jump occurs in these seeds


def test_drift_alone_stays_within_its_radius():
    c = MotionConfig(kind="moving", shift_rate=0.0, drift_radius=0.01)
    for seed in range(5):
        radius = np.linalg.norm(trajectory(c, seed)[:, :2], axis=1)
        assert radius.max() <= c.drift_radius + c.drift_speed * DT
        assert radius.max() > 0.9 * c.drift_radius  # it does reach the boundary


def test_after_a_shift_beyond_the_radius_the_drift_brings_the_phantom_back_smoothly():
    c = MotionConfig(kind="moving", shift_rate=0.0)
    m = PhantomMotion(c, DT)
    m.reset(np.random.default_rng(0))
    m.offset[:2] = (c.drift_radius, 0.0)
    m._shift = (0.0, m.offset[:2].copy(), np.array([0.03, 0.0]))  # by hand to 70 mm, 30 mm past the radius
    xy = np.array([m.step()[:2].copy() for _ in range(int(30 / DT))])
    end = int(round(c.shift_duration / DT)) - 1
    assert xy[end, 0] == pytest.approx(0.07)
    after = np.linalg.norm(np.diff(xy[end:], axis=0), axis=1)
    assert after.max() <= c.drift_speed * DT * 1.001  # the drift's own speed, no jump back to the boundary
    assert np.linalg.norm(xy[-1]) <= c.drift_radius + 1e-3  # back within the drift region in time
