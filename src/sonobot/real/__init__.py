"""The real system: a UR3 over ur_rtde, camera and US capture, recordings (issue 47).

Layers, each usable alone:

* :mod:`sonobot.real.robot`: the :class:`~sonobot.real.robot.Robot` interface (a Cartesian
  velocity-commanded arm with a force reading) and its PyBullet implementation,
  :class:`~sonobot.real.robot.SimRobot`.
* :mod:`sonobot.real.ur`: :class:`~sonobot.real.ur.URRobot`, the same interface over
  ``rtde_control`` / ``rtde_receive`` (the ``ur-rtde`` package).
* :mod:`sonobot.real.standin`: a stand-in for those two modules that drives the PyBullet
  arm, with the failure modes of a real arm (dropped connection, protective stop, late cycle).
* :mod:`sonobot.real.control`: F2D and D2F as velocity laws (pure numpy).
* :mod:`sonobot.real.loop`: the control loop (safety layer, pacing, recording).
* :mod:`sonobot.real.capture`: camera and US frames through OpenCV (or the simulator).
* :mod:`sonobot.real.recording`: the HDF5 episode format, its reader and the replay video.
* :mod:`sonobot.real.cli`: ``sonobot real run | check | replay``.

Frames and units everywhere: the world frame is the robot's base frame (x, y, z in
metres); forces are those the probe applies ON the environment (N, world frame; pressing
down gives a negative z force), as in the simulator.

The hardware modules (``ur-rtde``, ``opencv-python-headless``, ``h5py``) are an optional
extra, imported only when used: ``pip install sonobot[real]``.
"""

from __future__ import annotations

import importlib
from types import ModuleType

EXTRA_HINT = "pip install sonobot[real]"
"""How to install the optional dependencies of the real system."""


def require(module: str, what: str) -> ModuleType:
    """Import an optional dependency of the real system, or raise ImportError that names
    the package and how to install it (``pip install sonobot[real]``)."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(f"{what} needs the Python module {module!r}, which is not installed: {EXTRA_HINT}") from exc
