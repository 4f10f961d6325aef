"""The simulated world: robot model, F/T sensor, soft phantoms, motion, camera, state."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest

from sonobot.sim import urdf
from sonobot.sim.motion import MotionConfig
from sonobot.sim.phantoms import PAPER_PHANTOMS, PHANTOMS, PhantomSpec, TissueRegion
from sonobot.sim.world import CameraConfig, InterferenceConfig, World, WorldConfig


def dh_fk(q):
    """Independent standard-DH forward kinematics of the UR3 (base -> tool0)."""
    T = np.eye(4)
    for i in range(6):
        ct, st = math.cos(q[i]), math.sin(q[i])
        ca, sa = math.cos(urdf.UR3_ALPHA[i]), math.sin(urdf.UR3_ALPHA[i])
        a, d = urdf.UR3_A[i], urdf.UR3_D[i]
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
    return T


def hold(world, q_des, steps, kp=2500.0, kd=100.0, face_target=None):
    """Joint-space computed-torque hold (or track a probe-face position with PyBullet IK)."""
    c = world.client
    for _ in range(steps):
        if face_target is not None:
            q_des = np.array(c.calculateInverseKinematics(world.robot, world.face_link, list(face_target), [0, 0, 0, 1],
                                                          maxNumIterations=100, residualThreshold=1e-7))[:6]
        q, qd = world.joint_state()
        world.step(world.inverse_dynamics(q, qd, kp * (q_des - q) - kd * qd))


@pytest.fixture
def world():
    w = World(WorldConfig(phantom="phantom1"), seed=0)
    yield w
    w.close()


def test_shipped_urdf_is_the_generated_one():
    assert urdf.UR3_PROBE_URDF.read_text() == urdf.generate()


def test_every_link_has_a_real_inertial():
    root = ET.fromstring(urdf.UR3_PROBE_URDF.read_text())
    links = root.findall("link")
    assert len(links) == 10
    masses = {}
    for link in links:
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        masses[link.get("name")] = float(inertial.find("mass").get("value"))
        assert all(float(inertial.find("inertia").get(k)) > 0 for k in ("ixx", "iyy", "izz"))
    assert [masses[n] for n in urdf.LINK_NAMES] == [2.0, 3.42, 1.26, 0.8, 0.8, 0.35]
    limits = {j.get("name"): j.find("limit") for j in root.findall("joint") if j.get("type") == "revolute"}
    assert [float(limits[n].get("effort")) for n in urdf.JOINT_NAMES] == [56, 56, 28, 12, 12, 12]
    assert float(limits["elbow_joint"].get("upper")) == pytest.approx(math.pi)


def test_dh_forward_kinematics_equals_pybullet_tool_frame(world):
    c, rng = world.client, np.random.default_rng(3)
    tool0 = world.ft_joint - 1  # ft_sensor_link's frame is the flange tool0
    for _ in range(50):
        q = rng.uniform(-math.pi, math.pi, 6)
        for j, qj in zip(world.joint_ids, q):
            c.resetJointState(world.robot, j, qj)
        ls = c.getLinkState(world.robot, tool0, computeForwardKinematics=True)
        T = dh_fk(q)
        assert np.allclose(ls[4], T[:3, 3], atol=1e-5)
        assert np.allclose(np.array(c.getMatrixFromQuaternion(ls[5])).reshape(3, 3), T[:3, :3], atol=1e-5)


@pytest.mark.parametrize("force", [(0.0, 0.0, 8.0), (3.0, -2.0, 6.0)])
def test_known_static_press_reads_within_0_2_newton(world, force):
    """The environment pushes the probe face with a known force; the sensor reads the
    force the probe applies on the environment: its negative."""
    q0, _ = world.joint_state()
    hold(world, q0, 60)
    c = world.client
    for _ in range(240):
        pos, _ = world.probe_pose()
        c.applyExternalForce(world.robot, world.face_link, force, pos.tolist(), p.WORLD_FRAME)
        hold(world, q0, 1)
    assert np.allclose(world.read_wrench()[0], -np.asarray(force), atol=0.2)


def test_unloaded_sensor_reads_zero_in_any_pose(world):
    q = np.array([math.pi, -1.0, 1.2, -1.0, -1.2, 0.7])
    for j, qj in zip(world.joint_ids, q):
        world.client.resetJointState(world.robot, j, qj)
    hold(world, q, 120)
    assert np.linalg.norm(world.read_wrench()[0]) < 0.05


@pytest.mark.parametrize("name", sorted(PHANTOMS))
def test_force_indentation_slope_equals_configured_stiffness(name):
    w = World(WorldConfig(phantom=name), seed=0)
    w.reset(pose=(0.33, 0.0, 0.0))
    top = np.array([0.33, 0.0, float(w.phantom.surface_height(0.0, 0.0))])
    hold(w, None, 200, face_target=top + [0, 0, 0.004])
    depth, force = [], []
    for k in range(1, 360):  # press 9 mm at 6 mm/s
        z = top[2] + 0.004 - 0.013 * k / 360
        hold(w, None, 1, face_target=(top[0], top[1], z))
        depth.append(top[2] - w.probe_pose()[0][2])
        force.append(-w.read_wrench()[0][2])
    depth, force = np.array(depth) * 1000, np.array(force)
    m = (depth > 0.5) & (force < 15)
    slope = np.polyfit(depth[m], force[m], 1)[0]
    w.close()
    assert slope == pytest.approx(PHANTOMS[name].stiffness, rel=0.10)


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: PhantomSpec("x", "box", (0.1, 0.1, 0.05), stiffness=-1.0), "stiffness"),
        (lambda: WorldConfig(phantom="nope"), "phantom"),
        (lambda: CameraConfig(width=0), "width"),
        (lambda: CameraConfig(height=-4), "height"),
        (lambda: WorldConfig(placement_center=(1.5, 0.0)), "placement"),
        (lambda: PhantomSpec("x", "cone", (0.1, 0.1, 0.05)), "shape"),
        (lambda: TissueRegion("lesion", "ellipsoid", (0, 0, 0.02), (0.01, -0.01, 0.01)), "half_extents"),
        (lambda: MotionConfig(kind="wobble"), "kind"),
        (lambda: WorldConfig(physics_hz=100), "physics_hz"),
        (lambda: WorldConfig(table_stiffness=0.0), "table_stiffness"),
        (lambda: WorldConfig(table_damping=float("nan")), "table_damping"),
    ],
)
def test_invalid_config_is_refused_naming_the_field(make, field):
    with pytest.raises(ValueError, match=field):
        make()


def test_several_worlds_live_in_one_process_and_close():
    a, b = World(seed=0), World(WorldConfig(phantom="spine"), seed=1)
    assert a.client._client != b.client._client
    for w in (a, b):  # the camera and the F/T sensor draw through their world's one client
        assert w.camera.client is w.client and w.ft_sensor.client is w.client
    assert a.render().shape == b.render().shape == (128, 128, 3)
    a.close()
    assert b.read_wrench()[0].shape == (3,)  # b unaffected
    b.close()
    b.close()  # idempotent


def test_save_restore_replays_exactly():
    w = World(WorldConfig(phantom="phantom2", motion=MotionConfig(kind="moving")), seed=5)
    q0, _ = w.joint_state()
    hold(w, q0, 10)
    s = w.save_state()

    def run():
        hold(w, q0 + 0.05, 100)
        return np.concatenate([w.joint_state()[0], w.phantom_position])

    first = run()
    w.restore_state(s)
    assert np.allclose(run(), first)
    w.close()


def test_the_float_reads_of_the_control_loop_are_the_array_reads():
    from sonobot.sim.sensor import SensorConfig

    w = World(WorldConfig(sensor=SensorConfig(force_noise_std=0.3, torque_noise_std=0.01, force_bias=(0.5, -1.0, 2.0))), seed=3)
    q0, _ = w.joint_state()
    hold(w, q0 + 0.02, 5)
    s = w.save_state()
    force, position = w.sense_force()
    after = w.rng.bit_generator.state
    w.restore_state(s)
    force_list, position_tuple = w.sense_force_lists()
    assert force_list == force.tolist() and list(position_tuple) == position.tolist() and w.rng.bit_generator.state == after
    q, qd = w.joint_state()
    assert w.joint_lists() == (q.tolist(), qd.tolist())
    assert list(w.inverse_dynamics_list(q.tolist(), qd.tolist(), [0.1] * 6)) == w.inverse_dynamics(q, qd, np.full(6, 0.1)).tolist()
    w.close()


@pytest.mark.parametrize("kind", ["static", "moving", "breathing", "lifting"])
def test_motion_is_deterministic_and_bounded(kind):
    def trajectory(seed):
        w = World(WorldConfig(motion=MotionConfig(kind=kind)), seed=seed)
        q0, _ = w.joint_state()
        out = []
        for _ in range(6 * 240):  # 6 s
            hold(w, q0, 1)
            out.append(w.phantom_position.copy())
        w.close()
        return np.array(out)

    a, b = trajectory(7), trajectory(7)
    assert np.array_equal(a, b)
    dz = a[:, 2] - a[0, 2]
    if kind == "static":
        assert np.ptp(a, axis=0).max() == 0
    elif kind == "breathing":
        assert 0.005 <= dz.max() <= 0.0151 and np.ptp(a[:, :2], axis=0).max() == 0
    elif kind == "lifting":
        assert dz.min() >= -1e-12 and dz.max() > 0.01
    else:
        assert np.ptp(a[:, :2], axis=0).max() > 1e-3 and np.ptp(dz) == 0
        assert np.abs(trajectory(8) - a).max() > 1e-4  # another seed, another path


def test_phantom_frame_follows_the_moving_phantom():
    """The cached phantom transforms are those of the current pose, after motion and restore."""
    w = World(WorldConfig(phantom="phantom3", motion=MotionConfig(kind="moving")), seed=3)
    q0, _ = w.joint_state()
    s = w.save_state()

    def expected():
        T = np.eye(4)
        c, si = math.cos(w.phantom_yaw), math.sin(w.phantom_yaw)
        T[:3, :3] = [[c, -si, 0], [si, c, 0], [0, 0, 1]]
        T[:3, 3] = w.phantom_position
        pos, R = w.probe_pose()
        P = np.eye(4)
        P[:3, :3], P[:3, 3] = R, pos
        return T, np.linalg.inv(T) @ P, T[:3, :3] @ w.phantom.target_surface_point + T[:3, 3]

    for steps in (0, 240, 1):
        hold(w, q0, steps)
        T, T_probe, target = expected()
        np.testing.assert_array_equal(w.phantom_pose(), T)
        np.testing.assert_array_equal(w.probe_in_phantom(), T_probe)
        np.testing.assert_array_equal(w.target_position(), target)
        contact, T_view = w.probe_view(16)
        np.testing.assert_array_equal(contact, w.face_contact(16))
        np.testing.assert_array_equal(T_view, T_probe)
    w.phantom_pose()[:] = 0  # a copy: the world's own transform is untouched
    np.testing.assert_array_equal(w.phantom_pose(), T)
    w.restore_state(s)
    np.testing.assert_array_equal(w.phantom_pose(), expected()[0])
    w.close()


@pytest.mark.parametrize("size", [64, 128, 256])
def test_camera_images_and_depth(size):
    w = World(WorldConfig(camera=CameraConfig(width=size, height=size)), seed=0)
    rgb, depth = w.render(depth=True)
    assert rgb.dtype == np.uint8 and rgb.shape == (size, size, 3)
    assert depth.shape == (size, size) and np.all(np.isfinite(depth))
    assert 0.3 < float(np.median(depth)) < 1.5  # the table, at the scene's distance
    assert rgb.std() > 10  # not a blank frame
    w.close()


def test_occlusion_changes_the_view_and_push_moves_the_probe():
    w = World(WorldConfig(interference=InterferenceConfig(occlusion=True, occlusion_rate=50.0)), seed=0)
    clear = w.render()
    q0, _ = w.joint_state()
    hold(w, q0, 20)
    assert w.occluded
    assert np.abs(w.render().astype(int) - clear).mean() > 2
    p0 = w.probe_pose()[0]
    w.push(np.array([0.0, 0.0, 40.0]), 0.3)
    hold(w, q0, 48)
    assert np.linalg.norm(w.probe_pose()[0] - p0) > 0.003
    w.close()


def test_phantom_sets_draw_from_their_members_per_reset():
    assert {s.name for s in WorldConfig(phantom="random").candidate_phantoms()} == set(PAPER_PHANTOMS)
    assert {s.name for s in WorldConfig(phantom="any").candidate_phantoms()} == set(PHANTOMS)
    w = World(WorldConfig(phantom="any"), seed=0)
    try:
        seen = set()
        for seed in range(12):
            w.reset(seed=seed)
            seen.add(w.phantom.name)
    finally:
        w.close()
    assert "spine" in seen and len(seen) >= 3
    with pytest.raises(ValueError, match="'any'"):
        WorldConfig(phantom="anything")


def test_only_the_probe_may_touch_the_table(world):
    """The base and the shoulder stand on the table top; their collision shapes reach into it,
    and a contact there would brake the pan joint."""
    world.reset(seed=0)
    import pybullet as pb

    pb.performCollisionDetection(physicsClientId=world._cid)
    touching = {c[3] for c in pb.getContactPoints(world.robot, world.bodies["table"], physicsClientId=world._cid)}
    assert touching <= {world.probe_link, world.face_link}
