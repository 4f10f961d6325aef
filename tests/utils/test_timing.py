"""The machine description that bench and experiment outputs carry."""

import json

import numpy as np

from sonobot.utils.timing import CPU_FLAGS, PACKAGES, machine


def test_machine_names_the_versions_a_trajectory_depends_on():
    m = machine()
    assert set(m["packages"]) == set(PACKAGES)
    assert m["packages"]["numpy"] == np.__version__ and m["packages"]["pybullet"] is not None
    assert set(m["cpu_flags"]) <= set(CPU_FLAGS) and m["cores"] >= 1 and m["cpu"]
    assert json.loads(json.dumps(m)) == m  # it goes into JSON files as it is
