"""Results do not depend on the speed path: seeded privileged-controller episodes step for step
as main at 16014ce recorded them (tests/env/trajectory.py), with the arm's float loop and with
its numpy reference loop."""

from pathlib import Path

import numpy as np
import pytest

from .trajectory import record

RECORDED = Path(__file__).with_name("trajectory_main.npz")


@pytest.fixture(scope="module")
def fast():
    return record()


def test_seeded_episodes_are_the_ones_main_recorded(fast):
    main = np.load(RECORDED)
    assert set(fast) == set(main.files)
    assert int((main["us_sum"] > 0).sum()) >= 40  # the episodes image: the US path is on the record
    for key in main.files:
        # exact on the recording machine; another CPU's kernels round the last bits differently (the MI
        # reward of one step of 210 differs by 3e-6 relative on another AMD EPYC, at cc881fc as after it)
        np.testing.assert_allclose(fast[key], main[key], rtol=1e-5, atol=1e-6, err_msg=key)


def test_the_float_loop_and_the_numpy_reference_loop_give_the_same_episodes(fast):
    reference = record(reference=True)
    for key in fast:
        np.testing.assert_array_equal(fast[key], reference[key], err_msg=key)
