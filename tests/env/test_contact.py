"""Contact read from the F/T sensor: a threshold on the force's magnitude with hysteresis (no simulator)."""

import numpy as np
import pytest

from sonobot.env.contact import ContactConfig, ForceContact


def readings(magnitudes, direction=(0.0, 0.0, -1.0)):
    return [m * np.asarray(direction) for m in magnitudes]


def test_contact_needs_the_on_threshold_and_holds_down_to_the_off_one():
    contact = ForceContact(ContactConfig(on_n=0.5, off_n=0.25))
    states = [contact.update(f) for f in readings([0.0, 0.3, 0.49, 0.5, 0.3, 0.26, 0.24, 0.4, 12.0])]
    assert states == [False, False, False, True, True, True, False, False, True]


def test_the_noise_of_the_sensor_in_free_air_never_reads_as_contact():
    rng = np.random.default_rng(0)
    contact = ForceContact()
    assert not any(contact.update(rng.normal(0.0, 0.05, 3)) for _ in range(10_000))  # the env's default noise, 0.05 N per axis


def test_a_push_on_a_slope_counts_by_its_magnitude_and_reset_forgets():
    contact = ForceContact()
    assert contact.update(np.array([0.5, 0.0, -0.2]))  # mostly sideways: |F| = 0.54 N, its normal part 0.2 N
    contact.reset()
    assert not contact.in_contact
    assert not contact.update(np.array([0.0, 0.0, -0.3]))  # below on_n after the reset


@pytest.mark.parametrize("kwargs", [{"on_n": 0.0}, {"off_n": 0.5}, {"off_n": -0.1}, {"on_n": float("nan")}, {"on_n": True}, {"on_n": 200.0}])
def test_bad_thresholds_are_refused(kwargs):
    with pytest.raises(ValueError, match="ContactConfig"):
        ContactConfig(**kwargs)


@pytest.mark.parametrize("bad", [np.array([0.0, np.nan, 1.0]), np.zeros(2), "force"])
def test_a_bad_reading_is_refused_and_leaves_the_state(bad):
    contact = ForceContact()
    contact.update(np.array([0.0, 0.0, -5.0]))
    with pytest.raises(ValueError, match="three finite numbers"):
        contact.update(bad)
    assert contact.in_contact
