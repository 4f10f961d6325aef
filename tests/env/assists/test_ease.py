"""Easing the press while the policy pushes sideways at the bound and the probe is stuck."""

from argparse import Namespace

import numpy as np
import pytest

from sonobot.agents.finishers import BY_NAME
from sonobot.env.assists import EaseConfig, PressEaser, USSearch, apply_assists

from .stub import stub


def easer_on_stub(config=None, raw: bool = False) -> PressEaser:
    """An easer on a stand-in env ([-1, 1] scaling, or newtons with `raw`), reset."""
    easer = PressEaser(stub(raw=raw), config)
    easer.reset()
    return easer

PUSH = np.array([0.9, -0.3, -0.95], np.float32)  # sideways at the bound, pressing


def info(t, x_mm=0.0, contact=True):
    return {"in_contact": contact, "time_s": t, "probe_position": np.array([x_mm * 1e-3, 0.0, 0.05])}


def run(easer, action, xs_mm, contacts=None, t0=0.1):
    """The normal commands the easer gives over steps of 0.1 s with the probe at `xs_mm`."""
    contacts = contacts or [True] * len(xs_mm)
    return [round(float(easer.finish(action, info(t0 + 0.1 * k, x, c))[2]), 3) for k, (x, c) in enumerate(zip(xs_mm, contacts))]


def test_a_stuck_probe_pushing_at_the_bound_has_its_press_eased():
    easer = easer_on_stub()  # 0.5 s of contact, under 10 mm/s, lateral above 0.8
    assert run(easer, PUSH, [0.0] * 8) == [-0.95] * 5 + [-0.475] * 3
    assert easer.eased
    assert run(easer_on_stub(EaseConfig(factor=0.2)), PUSH, [0.0] * 7)[-1] == -0.19


def test_nothing_changes_while_the_probe_slides_the_push_is_moderate_or_in_free_air():
    assert run(easer_on_stub(), PUSH, [2.0 * k for k in range(10)]) == [-0.95] * 10  # 20 mm/s: it slides
    assert run(easer_on_stub(), PUSH, [0.5 * k for k in range(10)])[-1] == -0.475  # 5 mm/s: stuck
    moderate = np.array([0.5, 0.5, -0.95], np.float32)  # norm 0.71
    assert run(easer_on_stub(), moderate, [0.0] * 10) == [-0.95] * 10
    easer = easer_on_stub()
    air = easer.finish(PUSH, info(1.0, contact=False))
    assert air is PUSH and not easer.eased  # the same array, untouched


def test_losing_contact_or_a_new_episode_starts_the_track_again():
    easer = easer_on_stub()
    assert run(easer, PUSH, [0.0] * 7)[-1] == -0.475
    lost = run(easer, PUSH, [0.0] * 8, contacts=[False] + [True] * 7, t0=0.8)
    assert lost == [-0.95] * 6 + [-0.475] * 2  # 0.5 s of contact again before it eases
    run(easer, PUSH, [0.0] * 7, t0=1.6)
    easer.reset()  # a new episode
    assert run(easer, PUSH, [0.0] * 3, t0=2.3) == [-0.95] * 3


def test_the_easer_is_deterministic_and_scales_only_the_normal_command():
    xs = [0.0, 0.3, 0.1, 0.2, 0.0, 0.1, 0.4, 0.2]
    first, second = easer_on_stub(), easer_on_stub()
    for k, x in enumerate(xs):
        a, b = first.finish(PUSH, info(0.1 + 0.1 * k, x)), second.finish(PUSH, info(0.1 + 0.1 * k, x))
        assert np.array_equal(a, b) and np.array_equal(a[:2], PUSH[:2])
    raw = easer_on_stub(raw=True)  # the raw env's newtons: 10.8 N sideways is below 0.8 × 15
    assert run(raw, np.float32([9.0, 6.0, -14.0]), [0.0] * 7)[-1] == -14.0
    assert run(easer_on_stub(raw=True), np.float32([14.0, 0.0, -14.0]), [0.0] * 7)[-1] == -7.0


def test_after_the_search_and_refusing_bad_settings_and_info():
    searched = apply_assists(stub([{**info(0.0, contact=False), "us_similarity": 0.0}], raw=True), [{"name": "us_search"}, {"name": "ease_press"}])
    assert isinstance(searched, USSearch) and isinstance(searched.env, PressEaser)  # the first entry acts first
    searched.reset(seed=0)
    searched.step(PUSH)
    np.testing.assert_allclose(searched.unwrapped.actions[0], PUSH)  # in free air both pass
    with pytest.raises(ValueError, match="probe_position"):
        easer_on_stub().finish(PUSH, {"in_contact": True, "time_s": 0.1})
    with pytest.raises(ValueError, match="info of the last step"):
        easer_on_stub().finish(PUSH, None)
    for field, value in (("factor", 1.0), ("factor", -0.1), ("lateral_above", 0), ("still_speed_mm_s", float("nan")),
                         ("window_s", 11), ("window_s", True)):
        with pytest.raises(ValueError, match=f"EaseConfig.{field}"):
            EaseConfig(**{field: value})
    with pytest.raises(ValueError, match="takes a EaseConfig"):
        PressEaser(stub(), {"factor": 0.3})


def test_ease_settings_from_the_command_line():
    ease_config_from_args = BY_NAME["ease_press"].config_from_args
    assert ease_config_from_args(Namespace(ease_press=False, ease_settings=None)) is None
    assert ease_config_from_args(Namespace(ease_press=True, ease_settings=None)) == EaseConfig()
    assert ease_config_from_args(Namespace(ease_press=True, ease_settings='{"factor": 0.3}')) == EaseConfig(factor=0.3)
    for on, text, message in ((False, '{"factor": 0.3}', "give that too"), (True, "{nope", "not JSON"),
                              (True, '{"nope": 1}', "EaseConfig fields"), (True, '{"factor": 2}', "EaseConfig.factor")):
        with pytest.raises(ValueError, match=message):
            ease_config_from_args(Namespace(ease_press=on, ease_settings=text))


def test_on_the_domes_flank_the_eased_press_lets_the_probe_climb():
    import gymnasium as gym

    import sonobot.env  # noqa: F401
    from sonobot.baselines.scripted import PrivilegedController

    def climb(eased: bool):
        """The probe's offset across the dome (mm) from its target after being pushed 17 mm down
        the flank and then pushed back at 13 N (0.87 of the bound) with a 15 N press for 0.8 s."""
        env = gym.make("sonobot/UltrasoundScan-v0", phantom="phantom3", max_episode_seconds=20.0)
        easer = PressEaser(env) if eased else None  # in newtons, on the raw env
        obs, info = (easer or env).reset(seed=3)
        ctrl = PrivilegedController(env.unwrapped)
        while info["time_s"] < 6.0:  # the controller presses on the target, on top of the dome
            obs, _, terminated, truncated, info = env.step(ctrl.act(info))
        t1, offsets, contact = info["time_s"], [], []
        while info["time_s"] < t1 + 1.3:
            down = info["time_s"] < t1 + 0.5
            action = np.float32([0.0, 15.0 if down else -13.0, -15.0])
            if not down and easer is not None:
                action = easer.finish(action, info)
            obs, _, terminated, truncated, info = env.step(action)
            offsets.append(1e3 * (info["probe_position"][1] - info["privileged"]["target_position"][1]))
            contact.append(info["in_contact"])
            assert not (terminated or truncated)
        env.close()
        return offsets, all(contact)

    stuck, coupled = climb(False)
    eased, coupled_eased = climb(True)
    assert stuck[4] > 12.0 and eased[4] == stuck[4]  # 0.5 s pushed down the flank, the same in both
    assert min(stuck[6:]) > 15.0  # pushed back at 13 N under a 15 N press, it stays on the flank (17.5 mm)
    assert eased[-1] < 10.0 < stuck[-1]  # with the press eased it climbs back towards the target (8.6 mm)
    assert coupled and coupled_eased
