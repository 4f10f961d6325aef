"""The evaluation's touch-down offset: how far from the target the probe first couples."""

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401  (registers the envs)
from sonobot.evaluation import run_episode, summarize


@pytest.fixture(scope="module")
def env():
    env = gym.make("sonobot/UltrasoundScanPosition-v0", phantom="phantom1", image_size=32, max_episode_seconds=8.0)
    yield env
    env.close()


def descend_beside_target(env, offset_m: float):
    """D2F: move over the target shifted `offset_m` along the phantom's x, then straight down (reads the true
    target: a test's scripted policy)."""
    u = env.unwrapped

    def act(obs, info):
        d = u.world.target_position() + np.array([offset_m, 0.0, 0.0]) - u.arm.position
        step = np.array([d[0], d[1], 0.0]) if np.hypot(d[0], d[1]) > 1e-3 else np.array([0.0, 0.0, -1.0])
        return np.clip(step, env.action_space.low, env.action_space.high)
    return act


def test_touchdown_offset_is_where_the_probe_first_couples(env):
    on = run_episode(env, descend_beside_target(env, 0.0), seed=0)
    beside = run_episode(env, descend_beside_target(env, 0.015), seed=0)
    assert on.touchdown_offset_mm < 3.0 and on.success
    assert 12.0 < beside.touchdown_offset_mm < 18.0 and not beside.success
    # it never moves laterally after the touch-down, so it ends where it touched down
    assert abs(beside.final_offset_mm - beside.touchdown_offset_mm) < 2.0
    summary = summarize([on, beside])
    assert summary["touchdown_offset_mm"] == pytest.approx(round((on.touchdown_offset_mm + beside.touchdown_offset_mm) / 2, 4), abs=1e-3)


def test_touchdown_offset_is_nan_without_a_us_image(env):
    hover = run_episode(env, lambda obs, info: np.zeros(3, np.float32), seed=1)
    assert np.isnan(hover.touchdown_offset_mm)
    assert summarize([hover])["touchdown_offset_mm"] is None
