"""The whole real-robot path (URRobot -> stand-in rtde modules -> PyBullet arm) and its faults."""

import numpy as np
import pytest

from sonobot.real.capture import FolderSource, SimCameraSource, SimUltrasoundSource
from sonobot.real.control import LoopConfig
from sonobot.real.loop import PressPolicy, run_episode
from sonobot.real.recording import Recorder, read_recording
from sonobot.real.robot import ConnectionLost, SimRobot
from sonobot.real.standin import StandIn, StandInFaults, stand_in_world
from sonobot.real.ur import URConfig, URRobot
from sonobot.ultrasound import TemplateMatcher
from sonobot.ultrasound.templates import template

CONFIG = LoopConfig()


def _press(robot, seconds=2.0, **kwargs):
    return run_episode(robot, CONFIG, PressPolicy(12.0), seconds=seconds, **kwargs)


def test_full_path_connect_zero_approach_press_image_stop(rig, tmp_path):
    standin, robot = rig(force_bias=(0.0, 0.0, 3.0))  # a 3 N offset that zeroFtSensor removes
    camera, us = SimCameraSource(standin.world), SimUltrasoundSource(standin.world)
    matcher = TemplateMatcher(template(standin.world.phantom, normal_force=12.0))
    rec = Recorder(tmp_path / "ep.h5", {"test": 1}, camera.size, us.size)
    result = _press(robot, seconds=2.5, camera=camera, us=us, matcher=matcher, recorder=rec)
    assert result.status == "completed", result.error
    normal = -result.forces[:, 2]
    assert abs(normal[0]) < 0.1  # zeroed in free space
    assert abs(normal[-125:].mean() - 12.0) < 0.5  # pressed
    assert "speedStop" in standin.log.stops  # a normal stop at the end
    standin.run_unattended(0.05)
    assert not standin.robot.velocity.any()
    data = read_recording(tmp_path / "ep.h5")
    assert data.attrs["status"] == "completed"
    assert data.us["frames"][-1].max() > 0 and data.us["frames"][0].max() == 0  # an image once in contact, none before
    assert data.steps["similarity"][-1] > 0.2
    assert data.camera["frames"].shape[1:] == (*camera.size, 3)


def test_connection_drop_mid_press_stops_the_arm_within_a_cycle(rig, tmp_path):
    standin, robot = rig(StandInFaults(drop_connection_at=1.0))
    result = _press(robot, recorder=Recorder(tmp_path / "drop.h5", {}))
    standin.run_unattended(0.1)
    assert result.status == "error" and result.error_type == "ConnectionLost"
    assert "connection" in result.error and "dropped" in result.error
    assert -result.forces[-1, 2] > 5.0  # it happened mid-press
    assert standin.log.stops["watchdog"] - standin.log.faults["drop"] <= 1
    assert not standin.robot.velocity.any()
    data = read_recording(tmp_path / "drop.h5")
    assert data.attrs["status"] == "error" and "ConnectionLost" in data.attrs["error"]
    assert data.cycles["t"].size == result.cycles


def test_protective_stop_ends_the_episode(rig):
    standin, robot = rig(StandInFaults(protective_stop_at=1.0))
    result = _press(robot)
    assert result.error_type == "ProtectiveStop" and "protective stop" in result.error
    assert not standin.robot.velocity.any()


def test_force_over_the_limit_triggers_a_protective_stop_within_a_cycle(rig):
    standin, robot = rig(StandInFaults(push_at=1.0))
    result = _press(robot)
    assert result.error_type == "SafetyStop" and "20 N limit" in result.error
    assert standin.protective_stopped
    assert standin.log.stops["protective_stop"] - standin.log.over_limit <= 1


class _NaNAfter:
    def __init__(self, steps):
        self.steps, self.n = steps, 0

    def reset(self):
        self.n = 0

    def act(self, obs):
        self.n += 1
        return np.array([0.0, 0.0, np.nan if self.n > self.steps else -12.0])


def test_nan_action_is_refused_and_the_arm_stopped(rig):
    standin, robot = rig()
    result = run_episode(robot, CONFIG, _NaNAfter(5), seconds=2.0)
    assert result.error_type == "ValueError" and "non-finite action" in result.error and "not moved" in result.error
    assert result.cycles == 5 * CONFIG.cycles_per_action  # the refused step commanded nothing
    assert "speedStop" in standin.log.stops


def test_missing_camera_frame_ends_the_episode(rig, tmp_path):
    import cv2

    for i in range(3):
        cv2.imwrite(str(tmp_path / f"f{i}.png"), np.full((40, 60, 3), 50 * i, np.uint8))
    standin, robot = rig()
    camera = FolderSource(tmp_path, "camera", (32, 32))
    result = _press(robot, camera=camera, max_missing_frames=1)
    assert result.error_type == "FrameMissing" and "camera frame missing" in result.error
    assert result.cycles == 4 * CONFIG.cycles_per_action  # 3 frames, one miss tolerated, the second ends it
    assert "speedStop" in standin.log.stops


def test_a_short_late_cycle_is_counted_a_long_one_trips_the_watchdog(rig):
    standin, robot = rig(StandInFaults(late_cycles=(20, 40), late_by=0.003))
    result = _press(robot, seconds=1.0)
    assert result.status == "completed" and result.late_cycles == 2
    standin, robot = rig(StandInFaults(late_cycles=(20,), late_by=0.02))
    result = _press(robot, seconds=1.0)
    assert result.error_type == "RobotError" and "watchdog" in result.error
    assert "watchdog" in standin.log.stops


def test_unreachable_robot_is_a_clear_error(rig):
    standin, _ = rig()
    with pytest.raises(ConnectionLost, match="could not connect to the UR at 10.0.0.9"):
        URRobot(URConfig("10.0.0.9"), modules=standin.modules())


class _BrokenSensor:
    def zero(self):
        pass

    def read(self):
        return np.array([0.0, np.nan, 0.0]), np.zeros(3)


def test_external_force_sensor_plugs_in_and_a_nan_reading_stops_the_arm(rig):
    standin, _ = rig()
    robot = URRobot(URConfig(standin.hostname), modules=standin.modules(), force_sensor=_BrokenSensor())
    result = _press(robot)
    assert result.error_type == "SafetyStop" and "force" in result.error and result.cycles == 0
    assert standin.protective_stopped


def test_same_seed_same_trajectory(rig):
    traces = []
    for _ in range(2):
        _, robot = rig(force_noise_std=0.3, seed=4)
        traces.append(_press(robot, seconds=1.0).forces)
    np.testing.assert_array_equal(traces[0], traces[1])


def test_the_pybullet_arm_is_a_robot_too_and_runs_d2f():
    world = stand_in_world(start_z=0.07)
    try:
        robot = SimRobot(world, CONFIG.rate_hz)
        cfg = LoopConfig(action_mode="position")
        result = run_episode(robot, cfg, PressPolicy(12.0, "position", cfg.max_step), seconds=3.0)
        assert result.status == "completed", result.error
        assert abs(-result.forces[-60:, 2].mean() - 12.0) < 1.5
    finally:
        world.close()


def test_stand_in_refuses_a_rate_without_whole_physics_steps():
    world = stand_in_world(start_z=0.07)
    try:
        with pytest.raises(RuntimeError, match="cannot run at 100"):
            StandIn(world).connect("127.0.0.1", 100.0)
    finally:
        world.close()
