"""The stand-in rig: a PyBullet world behind fake ur_rtde modules, reached by URRobot."""

import pytest

from sonobot.real.standin import StandIn, StandInFaults, stand_in_world
from sonobot.real.ur import URConfig, URRobot


@pytest.fixture
def rig():
    """rig(faults=None, **world_options) -> (standin, robot); the probe starts 1 cm above phantom 1."""
    worlds = []

    def make(faults: StandInFaults | None = None, **options):
        options.setdefault("start_z", 0.07)
        world = stand_in_world(**options)
        worlds.append(world)
        standin = StandIn(world, faults=faults)
        return standin, URRobot(URConfig(standin.hostname), modules=standin.modules())

    yield make
    for w in worlds:
        w.close()
