"""Centring the target along the probe's array by what the US image shows."""

from argparse import Namespace

import gymnasium as gym
import numpy as np
import pytest

from sonobot.agents.finishers import BY_NAME, finisher_configs
from sonobot.env.assists import CentreConfig, USCentrer

from .stub import stub


def centrer_on_stub(config=None, raw: bool = False) -> USCentrer:
    """A centrer on a stand-in env ([-1, 1] scaling, or newtons with `raw`), reset."""
    centrer = USCentrer(stub(raw=raw), config)
    centrer.reset()
    return centrer

PRESS = np.array([0.1, -0.2, -0.95], np.float32)


def info(offset_mm=(2.0, 0.0), match=0.8, contact=True):
    return {"in_contact": contact, "us_lateral_offset": np.array([*offset_mm, 0.0]) * 1e-3, "us_lateral_match": match}


def test_the_command_is_pushed_against_the_offset_the_image_reads():
    centrer = centrer_on_stub()  # 3 N per mm, in the env stack's [-1, 1] scaling of 15 N
    out = centrer.finish(PRESS, info((2.0, 0.0)))
    assert np.allclose(out, [0.1 - 0.4, -0.2, -0.95]) and centrer.centred
    assert np.allclose(centrer.finish(PRESS, info((-1.0, 0.5))), [0.1 + 0.2, -0.2 - 0.1, -0.95])  # any direction in x-y
    assert np.allclose(centrer_on_stub(CentreConfig(gain_n_per_mm=1.5)).finish(PRESS, info((2.0, 0.0))), [-0.1, -0.2, -0.95])
    assert np.allclose(centrer.finish(PRESS, info((10.0, 0.0))), [-1.0, -0.2, -0.95])  # clipped to the bound
    raw = centrer_on_stub(raw=True)  # the raw env's newtons
    assert np.allclose(raw.finish(np.float32([1.0, 0.0, -12.0]), info((2.0, 0.0))), [-5.0, 0.0, -12.0])


def test_nothing_changes_in_free_air_without_an_image_or_on_a_poor_match():
    for i in (info(contact=False), info(match=0.3), info(offset_mm=(np.nan, np.nan)), info(match=float("nan"))):
        centrer = centrer_on_stub()
        assert centrer.finish(PRESS, i) is PRESS and not centrer.centred  # the same array, untouched
    assert centrer_on_stub(CentreConfig(min_match=0.2)).finish(PRESS, info(match=0.3)) is not PRESS


def test_the_wrapper_centres_by_the_last_steps_image_and_refuses_bad_settings_and_info():
    env = USCentrer(stub([info((1.0, 0.0))]))
    env.reset(seed=0)
    env.step(PRESS)
    np.testing.assert_allclose(env.unwrapped.actions[0], 15.0 * np.array([-0.1, -0.2, -0.95]), rtol=1e-5)  # newtons at the env
    with pytest.raises(ValueError, match="us_lateral_match"):
        centrer_on_stub().finish(PRESS, {"in_contact": True, "us_lateral_offset": np.zeros(3)})
    with pytest.raises(ValueError, match="info of the last step"):
        centrer_on_stub().finish(PRESS, None)
    with pytest.raises(ValueError, match="world 3-vector"):
        centrer_on_stub().finish(PRESS, {**info(), "us_lateral_offset": np.zeros(2)})
    for field, value in (("gain_n_per_mm", 0), ("gain_n_per_mm", 101), ("min_match", 1.5), ("min_match", float("nan"))):
        with pytest.raises(ValueError, match=f"CentreConfig.{field}"):
            CentreConfig(**{field: value})
    with pytest.raises(ValueError, match="UltrasoundScanEnv"):
        USCentrer(gym.make("CartPole-v1"))


def test_centre_settings_from_the_command_line():
    centre_config_from_args = BY_NAME["us_centre"].config_from_args
    assert centre_config_from_args(Namespace(us_centre=False, us_centre_settings=None)) is None
    assert centre_config_from_args(Namespace(us_centre=True, us_centre_settings=None)) == CentreConfig()
    got = centre_config_from_args(Namespace(us_centre=True, us_centre_settings='{"gain_n_per_mm": 2}'))
    assert got == CentreConfig(gain_n_per_mm=2)
    for on, text, message in ((False, '{"min_match": 0.3}', "give that too"), (True, "{nope", "not JSON"),
                              (True, '{"nope": 1}', "CentreConfig fields"), (True, '{"min_match": 2}', "CentreConfig.min_match")):
        with pytest.raises(ValueError, match=message):
            centre_config_from_args(Namespace(us_centre=on, us_centre_settings=text))
    off = dict(sweep=False, sweep_settings=None, us_search=False, us_search_settings=None, ease_press=False, ease_settings=None,
               across_gain=False, across_settings=None)
    assert finisher_configs(Namespace(**off, us_centre=True, us_centre_settings=None)) == {"us_centre": CentreConfig()}
    assert finisher_configs(Namespace(**off, us_centre=False, us_centre_settings=None)) == {}


def test_in_pybullet_the_image_reads_the_offset_and_centring_pulls_the_probe_onto_the_target():
    import sonobot.env  # noqa: F401
    from sonobot.baselines.scripted import PrivilegedController

    def hold(centre: bool, aside_mm=4.0):
        """The privileged controller, aiming `aside_mm` beside phantom 2's target along the array
        (world x), presses for 6 s, then 3 s more with the centring (if `centre`) on its commands:
        the probe's true offsets along x (mm) and the image's readings over the last second."""
        env = gym.make("sonobot/UltrasoundScan-v0", phantom="phantom2", max_episode_seconds=20.0)
        centrer = USCentrer(env) if centre else None  # in newtons, on the raw env
        obs, info = (centrer or env).reset(seed=3)
        ctrl = PrivilegedController(env.unwrapped)
        true_mm, read_mm, matches = [], [], []
        while info["time_s"] < 9.0:
            priv = info["privileged"]
            target = priv["target_position"]
            beside = {**info, "privileged": {**priv, "target_position": target + np.array([aside_mm * 1e-3, 0.0, 0.0])}}
            action = ctrl.act(beside)
            if centrer is not None and info["time_s"] >= 6.0:
                action = centrer.finish(action, info)
            obs, _, terminated, truncated, info = env.step(action)
            assert not terminated
            if info["time_s"] > 8.0:
                true_mm.append(1e3 * (info["probe_position"][0] - info["privileged"]["target_position"][0]))
                read_mm.append(1e3 * info["us_lateral_offset"][0])
                matches.append(info["us_lateral_match"])
        env.close()
        return np.array(true_mm), np.array(read_mm), np.array(matches)

    true_mm, read_mm, matches = hold(False)
    assert np.all((true_mm > 3.0) & (true_mm < 5.0))  # held 4 mm beside the target
    assert np.all(matches > 0.45) and np.median(np.abs(read_mm - true_mm)) < 1.0  # the image reads it
    assert np.mean(read_mm > 1.5) >= 0.7  # most frames on the right side (speckle moves the profile's peak)
    centred, _, _ = hold(True)
    # 1.5 N/mm towards 4 mm against 3 N/mm towards 0 would hold ~1.3 mm; with the phantom's stiffness split
    # before each step (WorldConfig.split_stiffness_before_step) the probe swings 1.8-3.6 mm over the last
    # second against 3.6-3.8 mm without the centring: it pulls towards the target, by more than 0.8 mm
    assert np.all(np.abs(centred) < true_mm.max()) and np.mean(np.abs(centred)) < np.mean(true_mm) - 0.8
