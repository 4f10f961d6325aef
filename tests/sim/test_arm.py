"""The F2D / D2F control chain in simulation: force convergence, speed limit, safety."""

import numpy as np
import pytest

from sonobot.control.safety import SafetyConfig
from sonobot.sim.arm import SPEED_LIMIT, WORKSPACE_HIGH, WORKSPACE_LOW, ArmController, ControllerConfig
from sonobot.sim.world import World, WorldConfig


def make(action_mode="force", phantom="phantom1", **kw):
    world = World(WorldConfig(phantom=phantom), seed=0)
    world.reset(pose=(0.30, 0.0, 0.0))  # phantom centred under the home pose
    safety = SafetyConfig(workspace_low=WORKSPACE_LOW, workspace_high=WORKSPACE_HIGH, **kw)
    return world, ArmController(world, ControllerConfig(action_mode=action_mode, safety=safety))


@pytest.mark.parametrize("phantom", ["phantom1", "phantom3"])
def test_contact_force_converges_to_the_command(phantom):
    world, arm = make(phantom=phantom)
    fz = []
    for _ in range(90):  # 9 s: descend ~11 cm at 2.4 cm/s, then press
        r = arm.apply(np.array([0.0, 0.0, -12.0]))
        assert r.safety_event is None
        fz.append(world.read_wrench()[0][2])
    last = np.array(fz[-20:])
    assert abs(last.mean() + 12.0) < 0.3 and last.std() < 0.3
    assert world.in_contact()
    world.close()


def test_free_space_speed_never_exceeds_3_cm_per_s():
    world, arm = make()
    speeds = []
    step = world.step

    def recording_step(tau):
        step(tau)
        speeds.append(np.linalg.norm(world.probe_velocity()))

    world.step = recording_step
    for a in ([15, 15, 15], [-15, -15, 15], [15, 0, 0], [-15, 0, 0], [0, 15, 0], [15, -15, 0]):
        for _ in range(6):
            arm.apply(np.array(a, float))
    assert max(speeds) <= SPEED_LIMIT
    assert max(speeds) > 0.8 * SPEED_LIMIT  # it does move like an "invisible hand"
    world.close()


def test_force_limit_triggers_retraction_and_is_reported():
    world, arm = make(force_limit=8.0, retract_distance=0.03)
    events = []
    for _ in range(120):
        r = arm.apply(np.array([0.0, 0.0, -12.0]))
        if r.safety_event:
            events.append(r.safety_event)
            z_trip = world.probe_pose()[0][2]
            break
    assert events == ["force_limit"]
    for _ in range(30):  # keeps retracting whatever the policy says, then holds
        arm.apply(np.array([0.0, 0.0, -15.0]))
    assert world.probe_pose()[0][2] > z_trip + 0.025
    assert np.linalg.norm(world.read_wrench()[0]) < 0.5
    world.close()


def test_non_finite_action_is_refused_and_the_robot_untouched():
    world, arm = make()
    q0, t0 = world.joint_state()[0], world.t
    for bad in ([np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]):
        with pytest.raises(ValueError, match="non-finite"):
            arm.apply(np.array(bad))
    with pytest.raises(ValueError, match="shape"):
        arm.apply(np.zeros(4))
    assert world.t == t0 and np.array_equal(world.joint_state()[0], q0)
    world.close()


def test_out_of_range_action_is_clipped():
    (w1, a1), (w2, a2) = make(), make()
    a1.apply(np.array([100.0, 0.0, 0.0]))
    a2.apply(np.array([15.0, 0.0, 0.0]))
    assert np.allclose(w1.joint_state()[0], w2.joint_state()[0])
    w1.close(), w2.close()


def test_agent_period_must_be_a_whole_multiple_of_the_physics_period():
    with pytest.raises(ValueError, match="whole multiple"):
        ControllerConfig(agent_hz=7.0).substeps(240)
    assert ControllerConfig(agent_hz=120.0).substeps(240) == 2


def test_position_mode_moves_by_bounded_increments():
    world, arm = make("position")
    p0 = world.probe_pose()[0]
    for _ in range(10):
        arm.apply(np.array([0.003, 0.0, 0.0]))
    for _ in range(5):
        arm.apply(np.zeros(3))
    d = world.probe_pose()[0] - p0
    assert d[0] == pytest.approx(0.03, abs=0.002) and abs(d[1]) < 1e-3 and abs(d[2]) < 1e-3
    arm.apply(np.array([1.0, 0.0, 0.0]))  # clipped to 3 mm
    assert world.probe_pose()[0][0] - p0[0] < 0.0345
    world.close()


def test_commands_never_leave_the_workspace_box():
    world, arm = make()
    for _ in range(60):
        arm.apply(np.array([-15.0, 15.0, 15.0]))
    p = world.probe_pose()[0]
    assert np.all(p >= np.array(WORKSPACE_LOW) - 0.003) and np.all(p <= np.array(WORKSPACE_HIGH) + 0.003)
    world.close()
