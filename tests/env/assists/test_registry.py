"""Assists composed from a list: the registry, the order, the checks of every entry."""

from argparse import Namespace

import numpy as np
import pytest

from sonobot.agents.finishers import FINISHERS, assist_list, finisher_configs
from sonobot.env.assists import (ASSISTS, AcrossConfig, AcrossGain, Assist, SearchConfig, Sweep, SweepConfig, USCentrer, apply_assists,
                                 assist_config, assist_entry)

from .stub import stub


def test_the_registry_names_every_assist_with_its_config_and_the_switches_follow_it():
    assert list(ASSISTS) == ["sweep", "us_search", "us_centre", "ease_press", "across_gain"]
    assert [f.name for f in FINISHERS] == list(ASSISTS)  # the switches chain them in the registry's order
    for name, (config_class, wrapper) in ASSISTS.items():
        assert issubclass(wrapper, Assist) and wrapper.name == name and wrapper.config_class is config_class
        assert assist_config(assist_entry(name, config_class())) == (name, config_class())  # entry -> config -> entry


def test_the_first_entry_acts_first_on_the_policys_action():
    contact = {"in_contact": True, "time_s": 2.0, "us_lateral_offset": np.array([0.001, 0.0, 0.0]), "us_lateral_match": 0.9}
    env = apply_assists(stub([contact], raw=True), [{"name": "sweep", "force_n": 3.0, "period_s": 8.0}, {"name": "across_gain", "gain": 2.0},
                                                      {"name": "us_centre"}])
    assert isinstance(env, Sweep) and isinstance(env.env, AcrossGain) and isinstance(env.env.env, USCentrer)
    env.reset(seed=0)
    env.step(np.array([0.0, 1.0, -12.0], np.float32))
    # the sweep adds (3, 0) N at t = 2 s, the gain doubles y, the centring pushes 3 N against 1 mm along x
    np.testing.assert_allclose(env.unwrapped.actions[0], [3.0 - 3.0, 2.0, -12.0], atol=1e-5)
    assert apply_assists(stub(), []).unwrapped is not None  # an empty list: the env itself


@pytest.mark.parametrize("entry,match", [({"name": "nope"}, "no assist is called 'nope'"), ({"force_n": 3.0}, "its 'name'"),
                                         ("sweep", "its 'name'"), ({"name": "sweep", "force": 3.0}, r"no setting\(s\) \['force'\]"),
                                         ({"name": "sweep", "force_n": 40.0}, "SweepConfig.force_n"),
                                         ({"name": "across_gain", "gain": 0}, "AcrossConfig.gain")])
def test_a_bad_entry_is_refused_naming_it_before_anything_is_wrapped(entry, match):
    with pytest.raises(ValueError, match=match):
        apply_assists(stub(), [{"name": "us_centre"}, entry])
    with pytest.raises(ValueError, match="a list of dicts"):
        apply_assists(stub(), {"name": "sweep"})


def test_settings_from_a_file_come_as_lists_and_the_switches_map_onto_the_list():
    assert assist_config({"name": "us_search", "amplitude_mm": [12, 6]}) == ("us_search", SearchConfig(amplitude_mm=(12, 6)))
    args = Namespace(sweep=True, sweep_settings='{"force_n": 2}', us_search=False, us_search_settings=None, us_centre=False,
                     us_centre_settings=None, ease_press=False, ease_settings=None, across_gain=True, across_settings=None)
    assert assist_list(finisher_configs(args)) == [assist_entry("sweep", SweepConfig(force_n=2)), assist_entry("across_gain", AcrossConfig())]
