"""The gain across the probe's array in contact (sonobot.env.assists.across)."""

from argparse import Namespace

import numpy as np
import pytest

from sonobot.agents.finishers import BY_NAME, FINISHERS
from sonobot.env.assists import AcrossConfig, AcrossGain

from .stub import stub


def across_on_stub(config=None, raw: bool = False) -> AcrossGain:
    """The gain on a stand-in env ([-1, 1] scaling, or newtons with `raw`), reset."""
    across = AcrossGain(stub(raw=raw), config)
    across.reset()
    return across

PRESS = np.array([0.1, -0.3, -0.95], np.float32)


def test_in_contact_only_the_command_across_the_array_is_scaled_and_clipped():
    out = across_on_stub().finish(PRESS, {"in_contact": True})
    assert np.allclose(out, [0.1, -0.48, -0.95]) and out is not PRESS
    assert np.allclose(across_on_stub(AcrossConfig(gain=4.0)).finish(PRESS, {"in_contact": True}), [0.1, -1.0, -0.95])  # the bound
    raw = across_on_stub(AcrossConfig(gain=2.0), raw=True)  # the raw env's newtons
    assert np.allclose(raw.finish(np.float32([1.0, 9.0, -12.0]), {"in_contact": True}), [1.0, 15.0, -12.0])
    assert across_on_stub().finish(PRESS, {"in_contact": False}) is PRESS  # free air: untouched


def test_gated_by_the_tilt_it_acts_on_a_flat_top_and_not_on_the_flank():
    gated = across_on_stub(AcrossConfig(gain=2.0, max_tilt_deg=8.0)).finish
    sliding = {"in_contact": True, "contact_force": [0.8, -0.9, -14.0]}  # flat, the couplant's friction tilts it by 5°
    assert np.allclose(gated(PRESS, sliding), [0.1, -0.6, -0.95])
    flank = {"in_contact": True, "contact_force": [0.0, 12.0 * np.tan(np.radians(12.0)), -12.0]}  # the dome's lesion, 12°
    assert gated(PRESS, flank) is PRESS
    assert gated(PRESS, {"in_contact": True, "contact_force": [0.0, 0.5, -0.5]}) is not PRESS  # under 2 N: read as flat
    with pytest.raises(ValueError, match="contact_force"):
        gated(PRESS, {"in_contact": True})
    assert np.allclose(across_on_stub(AcrossConfig(gain=2.0)).finish(PRESS, flank), [0.1, -0.6, -0.95])  # ungated: any slope
    wall = {"in_contact": True, "contact_force": [0.0, 2.0 * np.tan(np.radians(80.0)), -2.0]}  # tilted 80°
    assert across_on_stub(AcrossConfig(gain=2.0, max_tilt_deg=70.0)).finish(PRESS, wall) is PRESS  # past the surface frame's 60° cap
    for value in (0, -5, 91, float("inf"), False):
        with pytest.raises(ValueError, match="AcrossConfig.max_tilt_deg"):
            AcrossConfig(max_tilt_deg=value)


def test_it_applies_last_and_refuses_bad_settings_and_info():
    assert FINISHERS[-1].name == "across_gain"
    with pytest.raises(ValueError, match="in_contact"):
        across_on_stub().finish(PRESS, {})
    with pytest.raises(ValueError, match="info of the last step"):
        across_on_stub().finish(PRESS, None)
    for value in (0, -1, 11, float("nan"), True):
        with pytest.raises(ValueError, match="AcrossConfig.gain"):
            AcrossConfig(gain=value)
    with pytest.raises(ValueError, match="action mode is 'position'"):
        AcrossGain(stub(action_mode="position"))
    from_args = BY_NAME["across_gain"].config_from_args
    assert from_args(Namespace(across_gain=False, across_settings=None)) is None
    assert from_args(Namespace(across_gain=True, across_settings='{"gain": 1.3}')) == AcrossConfig(gain=1.3)
    with pytest.raises(ValueError, match="give that too"):
        from_args(Namespace(across_gain=False, across_settings='{"gain": 1.3}'))
