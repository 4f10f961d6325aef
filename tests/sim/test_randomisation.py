"""Domain randomisation: off by default (the env as before), drawn per reset from the seed, every range checked."""

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import sonobot.env  # noqa: F401
from sonobot.baselines.scripted import PrivilegedController
from sonobot.env.scan_env import ScanConfig, scan_config
from sonobot.sim.randomisation import LIMITS, RandomisationConfig
from sonobot.sim.world import World, WorldConfig

FULL = {"camera_eye_m": 0.15, "camera_target_m": 0.05, "camera_roll_deg": 10.0, "camera_fov_deg": 10.0, "lighting": True,
        "colour_jitter": 0.2, "stiffness_range": (0.5, 10.0), "friction_range": (0.05, 0.5)}

MAIN_DIGEST = "76565a2ff623a3040f90b83cbf5fbad3301f0073"
"""The digest of seeded privileged episodes (observations, rewards, F/T forces) on main at 788b45f, before randomisation existed."""


def episode_digest() -> str:
    h = hashlib.sha1()
    for opts in ({"phantom": "any"}, {"phantom": "random", "motion": "moving", "interference": "both", "stiffness_range": (1.0, 5.0)}):
        env = gym.make("sonobot/UltrasoundScan-v0", **opts)
        ctrl = PrivilegedController(env.unwrapped)
        for seed in (3, 4):
            obs, info = env.reset(seed=seed)
            h.update(obs.tobytes())
            for _ in range(40):
                obs, r, te, tr, info = env.step(ctrl.act(info))
                h.update(obs.tobytes())
                h.update(np.float64(r).tobytes())
                h.update(np.asarray(info["contact_force"]).tobytes())
                if te or tr:
                    break
        env.close()
    return h.hexdigest()


def test_the_default_env_is_the_one_before_randomisation():
    assert not RandomisationConfig().active and ScanConfig().randomisation == RandomisationConfig()
    assert episode_digest() == MAIN_DIGEST


def world_of(seed: int, **randomisation) -> dict:
    """What a reset with `randomisation` drew: camera matrices, light, colours, stiffness, friction, phantom."""
    env = gym.make("sonobot/UltrasoundScan-v0", phantom="procedural", randomisation=randomisation)
    obs, info = env.reset(seed=seed)
    w = env.unwrapped.world
    c = w.client
    drawn = {
        "view": w.camera_matrices(), "light": dict(w.camera.light),
        "table_rgba": c.getVisualShapeData(w.bodies["table"])[0][7], "phantom_rgba": c.getVisualShapeData(w.phantom_id)[0][7],
        "stiffness": w.phantom.stiffness, "friction": c.getDynamicsInfo(w.phantom_id, -1)[1], "phantom": w.phantom,
        "image": obs.copy(),
    }
    env.close()
    return drawn


def same(a: dict, b: dict, keys=None) -> bool:
    """Whether two draws agree on `keys` (all: None)."""
    def equal(x, y, key):
        return x == y if key in ("light", "phantom") else np.array_equal(np.asarray(x, float), np.asarray(y, float))

    return all(equal(a[k], b[k], k) for k in keys or a)


def test_the_same_seed_gives_the_same_world_and_another_seed_another():
    a, b, c = world_of(7, **FULL), world_of(7, **FULL), world_of(8, **FULL)
    assert same(a, b)
    for key in ("view", "light", "table_rgba", "phantom_rgba", "stiffness", "friction", "phantom", "image"):
        assert not same(a, c, [key]), key
    assert 0.5 <= a["stiffness"] <= 10.0 and 0.05 <= a["friction"] <= 0.5
    plain = world_of(7)
    assert plain["light"] == {} and not same(plain, a, ["view"])


def test_camera_draws_stay_within_their_ranges():
    cfg = WorldConfig(randomisation=RandomisationConfig(camera_eye_m=0.15, camera_target_m=0.05, camera_roll_deg=10.0, camera_fov_deg=10.0))
    w = World(cfg, seed=0)
    try:
        eye0, tgt0 = np.asarray(cfg.camera.eye), np.asarray(cfg.camera.target)
        for seed in range(20):
            w.reset(seed=seed)
            eye, target, up, fov = w.randomised["camera"]
            assert np.all(np.abs(np.asarray(eye) - eye0) <= 0.15) and np.all(np.abs(np.asarray(target) - tgt0) <= 0.05)
            axis = (np.asarray(target) - eye) / np.linalg.norm(np.asarray(target) - eye)
            unrolled, rolled = (np.asarray(v) - axis * np.dot(v, axis) for v in (cfg.camera.up, up))  # across the optical axis
            roll = np.degrees(np.arccos(np.dot(unrolled, rolled) / np.linalg.norm(unrolled) / np.linalg.norm(rolled)))
            assert roll <= 10.0 + 1e-6 and abs(fov - cfg.camera.fov_deg) <= 10.0
            assert np.allclose(w.camera.eye, eye) and np.allclose(w.camera.target, target)
    finally:
        w.close()


@pytest.mark.parametrize("name", [*LIMITS, "stiffness_range", "friction_range", "lighting"])
def test_every_range_is_validated_with_its_name(name):
    bad = {"stiffness_range": (0.1, 5.0), "friction_range": (0.5, 0.1), "lighting": 1}.get(name, LIMITS.get(name, 0) + 0.01)
    with pytest.raises(ValueError, match=f"randomisation.{name}"):
        RandomisationConfig(**{name: bad})
    with pytest.raises(ValueError, match=f"randomisation.{name}"):
        scan_config(None, {"randomisation": {name: bad}})
    with pytest.raises(ValueError, match=f"randomisation.{name}"):
        RandomisationConfig(**{name: -1.0 if name in LIMITS else (float("nan"), 1.0)})


def test_unknown_options_and_a_second_stiffness_range_are_refused():
    with pytest.raises(ValueError, match="randomisation.camera_ey"):
        scan_config(None, {"randomisation": {"camera_ey": 0.1}})
    with pytest.raises(ValueError, match="stiffness_range and randomisation.stiffness_range"):
        ScanConfig(stiffness_range=(1.0, 2.0), randomisation={"stiffness_range": (1.0, 2.0)})


def test_randomisation_is_an_option_of_evaluate_and_train():
    import argparse

    from sonobot.agents.evaluate import EvaluateConfig
    from sonobot.agents.train import add_env_arguments, env_options_from_args
    from sonobot.cli import build_parser
    from sonobot.config import config_from_args

    argv = ["evaluate", "--set", "env.randomisation.camera_roll_deg=5", "--set", "env.randomisation.friction_range=[0.1, 0.2]"]
    cfg = config_from_args(build_parser(argv).parse_args(argv), EvaluateConfig)
    assert scan_config(None, cfg.env).randomisation == RandomisationConfig(camera_roll_deg=5.0, friction_range=(0.1, 0.2))
    parser = argparse.ArgumentParser()
    add_env_arguments(parser)
    opts = env_options_from_args(parser.parse_args(["--randomise", "lighting=true", "--randomise", "stiffness_range=[0.5, 10]"]))
    assert ScanConfig(**opts).randomisation == RandomisationConfig(lighting=True, stiffness_range=(0.5, 10.0))
    with pytest.raises(ValueError, match="randomisation.colour_jitter"):
        env_options_from_args(parser.parse_args(["--randomise", "colour_jitter=2"]))


def test_a_snapshot_keeps_the_draws_of_its_episode():
    w = World(WorldConfig(phantom="any", randomisation=RandomisationConfig(**FULL)), seed=0)
    try:
        def scene():
            c = w.client
            return (w.camera_matrices(), dict(w.camera.light), c.getVisualShapeData(w.phantom_id)[0][7],
                    c.getVisualShapeData(w.bodies["table"])[0][7], c.getDynamicsInfo(w.phantom_id, -1)[1], w.phantom.name)

        w.reset(seed=1)
        saved, before = w.save_state(), scene()
        w.reset(seed=2)
        assert scene()[2:5] != before[2:5]
        w.restore_state(saved)
        after = scene()
        assert np.array_equal(after[0], before[0]) and after[1:] == before[1:]
    finally:
        w.close()
