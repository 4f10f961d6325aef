"""The camera's renderers: TinyRenderer (the default) and OpenGL through PyBullet's EGL plugin."""

import numpy as np
import pytest

from sonobot.sim.camera import CameraConfig, egl_plugin_path
from sonobot.sim.world import World, WorldConfig


def _egl_or_skip():
    try:
        egl_plugin_path()
    except ValueError as exc:
        pytest.skip(str(exc))
    try:
        world = World(WorldConfig(camera=CameraConfig(width=32, height=32, renderer="egl")), seed=0)
    except ValueError as exc:  # the plugin is there but no EGL display is
        pytest.skip(str(exc))
    world.close()


def _frame(renderer: str, seed: int) -> np.ndarray:
    with World(WorldConfig(camera=CameraConfig(width=64, height=64, renderer=renderer)), seed=seed) as world:
        return world.render()


def test_the_egl_renderer_draws_the_same_scene_as_tinyrenderer_with_other_pixels():
    _egl_or_skip()
    tiny, egl = _frame("tiny", 3), _frame("egl", 3)
    assert egl.shape == tiny.shape == (64, 64, 3) and egl.dtype == np.uint8
    assert not np.array_equal(egl, tiny)  # another rasteriser: the renderer did switch
    assert np.corrcoef(egl.astype(float).ravel(), tiny.astype(float).ravel())[0, 1] > 0.6  # the same view of the same scene
    assert np.array_equal(egl, _frame("egl", 3))  # same seed, same image
    assert not np.array_equal(egl, _frame("egl", 4))  # another draw of the world


def test_an_unknown_renderer_is_refused_by_name():
    import gymnasium as gym

    import sonobot.env  # noqa: F401 (registers the env)

    with pytest.raises(ValueError, match="CameraConfig.renderer must be one of"):
        CameraConfig(renderer="opengl")
    with pytest.raises(ValueError, match="renderer must be one of"):
        gym.make("sonobot/UltrasoundScan-v0", renderer="opengl")


def test_a_missing_egl_plugin_gives_a_clear_error(monkeypatch):
    import pkgutil

    monkeypatch.setattr(pkgutil, "get_loader", lambda name: None)
    with pytest.raises(ValueError, match="eglRenderer plugin"):
        World(WorldConfig(camera=CameraConfig(width=32, height=32, renderer="egl")), seed=0)
