"""The F2D / D2F control chain in simulation: force convergence, speed limit, safety."""

import numpy as np
import pytest

from sonobot.control.safety import SafetyConfig
from sonobot.sim.arm import SPEED_LIMIT, WORKSPACE_HIGH, WORKSPACE_LOW, ArmController, ControllerConfig
from sonobot.sim.world import World, WorldConfig


def make(action_mode="force", phantom="phantom1", force_frame="world", **kw):
    world = World(WorldConfig(phantom=phantom), seed=0)
    world.reset(pose=(0.30, 0.0, 0.0))  # phantom centred under the home pose
    safety = SafetyConfig(workspace_low=WORKSPACE_LOW, workspace_high=WORKSPACE_HIGH, **kw)
    return world, ArmController(world, ControllerConfig(action_mode=action_mode, safety=safety, force_frame=force_frame))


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
    # press_stop_fraction 1: no press stop below the limit, so a 12 N press crosses 8 N
    world, arm = make(force_limit=8.0, retract_distance=0.03, press_stop_fraction=1.0)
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


def test_press_stop_keeps_the_controllers_own_peak_under_the_limit():
    # a 15 N press against an 8 N limit: the controller stops pressing at 0.85 x 8 = 6.8 N
    world, arm = make(force_limit=8.0)
    peaks = [arm.apply(np.array([0.0, 0.0, -15.0])) for _ in range(120)]
    assert all(r.safety_event is None and r.cycles_over_limit == 0 for r in peaks)
    assert 6.8 < max(r.max_force for r in peaks) < 8.0 * 1.1  # it does press up to the stop
    lateral = arm.apply(np.array([10.0, 0.0, -15.0]))  # motion across the force is kept
    assert lateral.path_length > 0 and lateral.max_force < 8.8
    world.close()


def test_every_control_cycle_is_checked_and_reported():
    world, arm = make(force_limit=8.0, press_stop_fraction=1.0)
    for _ in range(120):
        r = arm.apply(np.array([0.0, 0.0, -12.0]))
        assert len(r.cycle_forces) == arm.n_sub + (1 if _ == 0 else 0)  # the reset read, checked before the first command
        assert r.max_force == max(r.cycle_forces)
        if r.cycles_over_limit:
            # the step with the first cycle above the limit is the step that trips
            assert r.safety_event == "force_limit" and r.cycles_over_limit == sum(f > 8.0 for f in r.cycle_forces)
            break
    else:
        pytest.fail("the press never crossed the limit")
    world.close()


@pytest.mark.parametrize("safety, trip", [({}, None), ({"floor_tolerance": 0.0}, "workspace"), ({"floor_slowdown": 0.0}, "force_limit")])
def test_a_probe_that_touches_the_table_top_is_no_workspace_violation(safety, trip):
    # a light press where the table top is under the probe: with the defaults it lands and
    # stays; with no tolerance below the top it leaves the box, and without the slowdown it
    # hits the table at the speed limit (measured 29.7 N for a one-cycle impact)
    world = World(WorldConfig(phantom="phantom1"), seed=0)
    world.reset(pose=(0.45, 0.15, 0.0))  # the phantom away from the probe
    arm = ArmController(world, ControllerConfig(safety=SafetyConfig(**safety)))
    events = {r.safety_event for r in (arm.apply(np.array([0.0, 0.0, -2.0])) for _ in range(140))} - {None}
    assert events == ({trip} if trip else set())
    if trip is None:
        assert world.probe_pose()[0][2] < 0.002  # it did reach the table top
    world.close()


def test_non_finite_action_is_refused_and_the_robot_untouched():
    world, arm = make()
    q0, t0 = world.joint_state()[0], world.t
    for bad in ([np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]):
        with pytest.raises(ValueError, match="non-finite"):
            arm.apply(np.array(bad))
    with pytest.raises(ValueError, match="shape"):
        arm.apply(np.zeros(4))
    with pytest.raises(ValueError, match="real numbers"):
        arm.apply(np.array([1j, 0, 0]))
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


def on_the_dome_flank(force_frame):
    """The probe moved 40 mm off the dome's axis in free air, then pressed straight down for 7 s: (world, arm,
    the probe's x when the press began, its position after the press)."""
    world, arm = make(phantom="phantom3", force_frame=force_frame)
    for _ in range(15):
        arm.apply(np.array([-15.0, 0.0, 0.0]))
    x_air = arm.position[0]
    for _ in range(70):
        assert arm.apply(np.array([0.0, 0.0, -12.0])).safety_event is None
    return world, arm, x_air, arm.position.copy()


def test_in_the_surface_frame_a_press_on_a_slope_holds_and_the_probe_climbs_it():
    """World frame (the paper's law): the slope's push reads as lateral force, so a straight press slides the probe
    down the dome's flank. Surface frame: the press acts along the normal, the probe stays where it landed, and an
    uphill command at the bound climbs at nearly the free speed."""
    world, _, x_air, p = on_the_dome_flank("world")
    assert x_air - p[0] > 0.02  # slid more than 20 mm down the flank
    world.close()
    world, arm, x_air, p = on_the_dome_flank("surface")
    assert abs(p[0] - x_air) < 0.005 and world.in_contact()
    assert np.linalg.norm(world.read_wrench()[0]) == pytest.approx(12.0, abs=1.0)  # the press is the normal force
    for _ in range(10):
        assert arm.apply(np.array([15.0, 0.0, -12.0])).safety_event is None
    assert arm.position[0] - p[0] > 0.02 and arm.position[2] > p[2] and world.in_contact()  # 1 s: > 2 cm up the slope
    world.close()


def test_a_bad_force_frame_is_refused():
    with pytest.raises(ValueError, match="force_frame"):
        ControllerConfig(force_frame="tool")
    with pytest.raises(ValueError, match="surface_max_tilt_deg"):
        ControllerConfig(surface_max_tilt_deg=95.0)
    with pytest.raises(ValueError, match="needs action_mode 'force'"):
        ControllerConfig(action_mode="position", force_frame="surface")


STATE_ARRAYS = ("q_des", "qd_des", "p_des", "v_des", "anchor", "force", "force_filtered", "position")
"""The controller's state arrays that the float loop writes back."""


def _replay(world, arm, state, contact_points, actions, reference: bool):
    """From the world snapshot `state`, a copy of `arm` applies `actions`; its reports, joint states and state arrays."""
    import copy

    world.restore_state(state)
    assert world._contact_points == contact_points  # the stiffness split is part of the snapshot
    ctrl = copy.deepcopy(arm, memo={id(world): world})
    ctrl.reference = reference
    out = []
    for a in actions:
        r = ctrl.apply(a)
        scalars = (r.safety_event, r.max_force, r.cycles_over_limit, r.cycle_forces, r.path_length, r.torque_clamped, r.ik_failed,
                   ctrl.admittance.saturated, ctrl.safety.tripped)
        arrays = [*world.joint_state(), *(getattr(ctrl, k).copy() for k in STATE_ARRAYS), ctrl.admittance.x, ctrl.admittance.xdot]
        out.append((scalars, arrays))
    return out


@pytest.mark.parametrize("case", ["default", "trip", "surface", "clamped_torque"])
def test_the_float_loop_gives_the_numpy_reference_loop_numbers_on_random_states(case):
    """The F2D substeps in plain floats against the numpy loop (ArmController.reference), bit for bit,
    from random controller states (commanded velocity, admittance state, filtered force) under random
    actions: the press stop, the acceleration limit, the workspace box, torque clamps and a trip in
    the middle of an agent step (the float loop hands the rest of the step to the numpy loop) included."""
    rng = np.random.default_rng({"default": 0, "trip": 1, "surface": 2, "clamped_torque": 3}[case])
    kw = {"force_limit": 9.0, "press_stop_fraction": 1.0} if case == "trip" else {}
    world, arm = make(phantom="phantom3" if case == "surface" else "phantom1", force_frame="surface" if case == "surface" else "world", **kw)
    for _ in range(70):  # down onto the phantom
        arm.apply(np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), -4.0 if case == "trip" else -15.0]))
    assert world.in_contact() and not arm.safety.tripped
    if case == "clamped_torque":
        arm._torque_limits = np.array([40.0, 40.0, 12.0, 0.5, 0.5, 0.5])
    events = 0
    for trial in range(4):
        arm.v_des = arm.v_des + rng.normal(0, 0.01, 3)
        arm.admittance.reset(arm.admittance.x + rng.normal(0, 1e-3, 3), rng.normal(0, 0.02, 3))
        arm.force_filtered = arm.force_filtered + rng.normal(0, 2.0, 3)
        actions = rng.uniform(-15, 15, (6, 3))
        actions[:, 2] = -np.abs(actions[:, 2])
        state, points = world.save_state(), world._contact_points
        fast = _replay(world, arm, state, points, actions, reference=False)
        ref = _replay(world, arm, state, points, actions, reference=True)
        for (f_scalars, f_arrays), (r_scalars, r_arrays) in zip(fast, ref, strict=True):
            assert f_scalars == r_scalars
            for a, b in zip(f_arrays, r_arrays, strict=True):
                np.testing.assert_array_equal(a, b)
        events += sum(f[0][0] is not None or f[0][5] for f in fast)
        world.restore_state(state)
        arm.apply(actions[0])  # on to another state
    assert events > 0 or case in ("default", "surface")  # the trip and the clamp cases do trip and clamp
    world.close()
