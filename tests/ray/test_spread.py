"""Where work goes (sonobot.distributed.Spread): serial without Ray, a clear error for bad input
or a missing extra. These tests need no Ray."""

import sys

import pytest

from sonobot.distributed import Spread, fan_out


def test_bad_workers_and_addresses_are_refused_by_name():
    for workers in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="workers must be an integer >= 1"):
            Spread(workers=workers)
    with pytest.raises(ValueError, match="ray address"):
        Spread(address=" ")
    assert Spread().serial and not Spread(workers=2).serial and not Spread(address="auto").serial


def test_serial_work_needs_no_ray_and_asking_for_workers_without_it_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # as if the extra were not installed
    assert fan_out(abs, [-2, 3, -1], Spread()) == [2, 3, 1]
    with pytest.raises(ValueError, match=r"pip install 'sonobot\[ray\]'"):
        fan_out(abs, [-2, 3], Spread(workers=2))
