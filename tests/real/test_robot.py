"""The Robot interface's helpers and the PyBullet arm as a Robot."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sonobot.real.robot import Pacer, RobotState, SimRobot, check_state, rotation_vector


def test_rotation_vector_matches_scipy_including_half_turns():
    rng = np.random.default_rng(0)
    rots = list(Rotation.random(200, random_state=1))
    rots += [Rotation.from_rotvec(np.pi * a / np.linalg.norm(a)) for a in rng.normal(size=(50, 3))]  # exact half turns
    rots += [Rotation.from_rotvec((np.pi - 1e-4) * a / np.linalg.norm(a)) for a in rng.normal(size=(50, 3))]
    rots += [Rotation.identity(), Rotation.from_rotvec([1e-8, 0, 0]), Rotation.from_matrix(np.diag([1.0, -1.0, -1.0]))]
    for r in rots:
        R = r.as_matrix()
        ours = rotation_vector(R)
        np.testing.assert_allclose(Rotation.from_rotvec(ours).as_matrix(), R, atol=1e-7)
        assert np.linalg.norm(ours) <= np.pi + 1e-9


def test_check_state_names_the_bad_reading():
    good = RobotState(0.0, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    assert check_state(good) is good
    with pytest.raises(ValueError, match="robot reading torque must be finite"):
        check_state(RobotState(0.0, np.zeros(3), np.array([0.0, np.inf, 0.0]), np.zeros(3), np.zeros(3)))
    with pytest.raises(ValueError, match="position must have shape"):
        check_state(RobotState(0.0, np.zeros(3), np.zeros(3), np.zeros(2), np.zeros(3)))


def test_pacer_reports_an_overrun():
    pacer = Pacer(0.001, realtime=False)
    assert pacer.wait(Pacer.now() - 0.01) is True
    assert pacer.wait(Pacer.now() + 1.0) is False  # not realtime: returns at once


def test_physics_rate_for_a_control_rate():
    assert SimRobot.physics_hz_for(125.0) == 250
    assert SimRobot.physics_hz_for(500.0) == 500
    assert SimRobot.physics_hz_for(120.0) == 240
    with pytest.raises(ValueError, match="no whole-number physics rate"):
        SimRobot.physics_hz_for(33.3)


def test_sim_robot_refuses_bad_commands_and_holds_after_a_protective_stop():
    from sonobot.real.standin import stand_in_world

    world = stand_in_world(start_z=0.12)
    try:
        robot = SimRobot(world, 125.0)
        with pytest.raises(ValueError, match="velocity must be finite"):
            robot.command_velocity(np.array([0.0, np.nan, 0.0]), 1.0)
        z0 = robot.read().position[2]
        robot.command_velocity(np.array([0.0, 0.0, -0.02]), 1.0)
        for _ in range(60):
            robot.end_cycle(robot.start_cycle())
        z1 = robot.read().position[2]
        assert z1 < z0 - 0.005  # it moved down at the commanded speed (ramped)
        robot.protective_stop()
        robot.command_velocity(np.array([0.0, 0.0, -0.02]), 1.0)
        for _ in range(30):
            robot.end_cycle(robot.start_cycle())
        assert abs(robot.read().position[2] - z1) < 0.001  # halted: commands are ignored
    finally:
        world.close()
