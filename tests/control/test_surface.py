"""The desired force in the surface's frame (sonobot.control.surface): rotation properties and input checks."""

import math

import numpy as np
import pytest

from sonobot.control.surface import surface_command, surface_command_unchecked, surface_normal


def tilted(deg, azimuth_deg=30.0, magnitude=12.0):
    """A measured force pressing on a surface whose outward normal is tilted `deg` from the vertical."""
    t, a = math.radians(deg), math.radians(azimuth_deg)
    n = np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t)])
    return -magnitude * n, n


def test_flat_contact_leaves_the_command_as_it_is():
    c = np.array([10.0, -5.0, -12.0])
    assert np.allclose(surface_command(c, [0.0, 0.0, -12.0]), c)


@pytest.mark.parametrize("measured", [[0.0, 0.0, 0.0], [1.0, 0.5, -1.0], [3.0, 0.0, 4.0]])
def test_no_rotation_without_a_press_to_read(measured):
    c = np.array([10.0, -5.0, -12.0])
    assert np.allclose(surface_command(c, measured), c)
    assert np.allclose(surface_normal(measured), [0.0, 0.0, 1.0])


@pytest.mark.parametrize("deg", [10.0, 35.0, 50.0])
def test_the_press_acts_along_the_normal_and_the_lateral_command_along_the_slope(deg):
    measured, n = tilted(deg)
    c = np.array([9.0, -12.0, -10.0])
    out = surface_command(c, measured)
    assert np.allclose(surface_normal(measured), n)
    assert out @ n == pytest.approx(c[2])  # the press, along the normal
    tangential = out - (out @ n) * n
    assert np.linalg.norm(tangential) == pytest.approx(np.linalg.norm(c[:2]))
    assert np.linalg.norm(out) == pytest.approx(np.linalg.norm(c))
    # an uphill command (against the normal's horizontal part) gets a rising component
    uphill = -n[:2] / np.linalg.norm(n[:2]) * 15.0
    assert surface_command(np.array([*uphill, 0.0]), measured)[2] > 15.0 * math.sin(math.radians(deg)) - 1e-9


def test_the_tilt_is_bounded():
    measured, _ = tilted(80.0)
    n = surface_normal(measured, max_tilt_deg=60.0)
    assert math.degrees(math.acos(n[2])) == pytest.approx(60.0)
    assert np.linalg.norm(n) == pytest.approx(1.0)


def test_the_rotation_grows_continuously_from_contact():
    tilt = [math.degrees(math.acos(surface_normal(tilted(40.0, magnitude=m)[0], min_force=2.0)[2])) for m in (1.99, 2.0, 3.0, 4.0, 8.0)]
    assert tilt[0] == 0.0 and tilt[1] == pytest.approx(0.0, abs=1e-9)
    assert 0.0 < tilt[2] < tilt[3] == pytest.approx(40.0) and tilt[4] == pytest.approx(40.0)


def test_the_unchecked_form_gives_the_same():
    measured, _ = tilted(33.0, azimuth_deg=-120.0)
    c = np.array([-4.0, 7.0, -13.0])
    assert np.allclose(surface_command_unchecked(c, measured, 2.0, math.radians(60.0)), surface_command(c, measured))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"command": [1.0, float("nan"), 0.0]}, "command"),
        ({"command": [1.0, 0.0]}, "command"),
        ({"measured": [0.0, 0.0, float("inf")]}, "measured"),
        ({"min_force": 0.0}, "min_force"),
        ({"max_tilt_deg": 90.0}, "max_tilt_deg"),
        ({"max_tilt_deg": -1.0}, "max_tilt_deg"),
    ],
)
def test_bad_input_is_refused_by_name(kwargs, match):
    args = {"command": [1.0, 0.0, -10.0], "measured": [0.0, 0.0, -10.0], **kwargs}
    with pytest.raises(ValueError, match=match):
        surface_command(**args)
