"""kin.UR3 FK / Jacobian / analytic IK (sonobot.control.kinematics)."""

import math

import numpy as np
import pytest

from sonobot.control import UR3_LIMITS, IKError, JointLimits
from sonobot.control import kinematics as kin

RNG_SEED = 20240601


def random_configs(n: int, seed: int = RNG_SEED) -> np.ndarray:
    """Joint vectors drawn uniformly inside the kin.UR3 position limits (rad)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(UR3_LIMITS.lower_array, UR3_LIMITS.upper_array, size=(n, 6))


def angle_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest per-joint difference modulo 2*pi (rad), along the last axis."""
    return np.abs((a - b + math.pi) % (2 * math.pi) - math.pi).max(axis=-1)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def test_zero_configuration_matches_hand_computed_pose():
    d1, _, _, d4, d5, d6 = kin.UR3.d
    a2, a3 = kin.UR3.a[1], kin.UR3.a[2]
    T = kin.fk(np.zeros(6))
    # Every twist is about x: R = Rx(pi/2) Rx(-pi/2) ... = Rx(pi/2); the arm lies along -x,
    # the wrist offsets d4 and d6 point along -y, d5 points down.
    expected_position = (a2 + a3, -(d4 + d6), d1 - d5)
    np.testing.assert_allclose(T[:3, 3], expected_position, atol=1e-15)
    np.testing.assert_allclose(expected_position, (-0.4569, -0.19425, 0.06655), atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)
    np.testing.assert_array_equal(T[3], (0, 0, 0, 1))


def test_base_joint_rotates_whole_arm_about_z():
    T0 = kin.fk(np.zeros(6))
    T = kin.fk(np.array([math.pi / 2, 0, 0, 0, 0, 0]))
    rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(T[:3, 3], rz @ T0[:3, 3], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], rz @ T0[:3, :3], atol=1e-15)


def test_fk_all_frames_chain_to_fk():
    q = random_configs(1)[0]
    frames = kin.fk_all(q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_array_equal(frames[0], np.eye(4))
    np.testing.assert_allclose(frames[6], kin.fk(q), atol=1e-15)
    # Frame 1 sits at height d1 on the base axis.
    np.testing.assert_allclose(frames[1][:3, 3], (0, 0, kin.UR3.d[0]), atol=1e-15)


def test_ik_round_trip_at_random_configs():
    for q in random_configs(200):
        T = kin.fk(q)
        solutions = kin.ik_all(T)
        assert 1 <= solutions.shape[0] <= 8 and solutions.shape[1] == 6
        for s in solutions:
            np.testing.assert_allclose(kin.fk(s), T, rtol=0, atol=1e-9)
        # The configuration that generated the pose is one of the branches (mod 2*pi).
        assert angle_distance(solutions, q).min() < 1e-7


def test_ik_nearest_returns_the_generating_configuration_with_its_2pi_branch():
    for q in random_configs(100, seed=7):
        np.testing.assert_allclose(kin.ik_nearest(kin.fk(q), q), q, rtol=0, atol=1e-8)


def test_ik_nearest_follows_a_continuous_path_through_several_turns():
    t = np.linspace(0.0, 1.0, 400)
    start = np.array([0.1, -1.4, 1.6, -1.8, -1.5, 0.3])
    path = start + np.outer(t, [1.9 * math.pi, 0.5, -0.8, 1.0, 1.7 * math.pi, -1.9 * math.pi])
    q = path[0]
    for target in path[1:]:
        q_next = kin.ik_nearest(kin.fk(target), q)
        assert np.abs(q_next - q).max() < 0.05  # no branch jump between neighbouring poses
        q = q_next
    np.testing.assert_allclose(q, path[-1], atol=1e-8)


def test_ik_nearest_keeps_q6_at_a_wrist_singularity():
    q = np.array([0.4, -1.2, 1.3, -1.7, 0.0, 0.0])  # q5 = 0: joints 4 and 6 aligned
    q_ref = q + np.array([0, 0, 0, 0.3, 0, -0.3])  # same pose family, q4 + q6 unchanged
    q_ik = kin.ik_nearest(kin.fk(q), q_ref)
    np.testing.assert_allclose(kin.fk(q_ik), kin.fk(q), atol=1e-9)
    assert q_ik[5] == pytest.approx(q_ref[5], abs=1e-12)


def test_ik_nearest_respects_joint_limits():
    q = np.array([0.2, -1.0, -1.2, -1.0, 1.2, 0.1])  # elbow negative
    elbow_up_only = JointLimits(
        position_lower=(-2 * math.pi, -2 * math.pi, 0.0, -2 * math.pi, -2 * math.pi, -2 * math.pi),
        position_upper=UR3_LIMITS.position_upper,
    )
    q_ik = kin.ik_nearest(kin.fk(q), q, limits=elbow_up_only)
    assert q_ik[2] >= 0.0
    np.testing.assert_allclose(kin.fk(q_ik), kin.fk(q), atol=1e-9)
    assert elbow_up_only.within_position(q_ik)


def test_ik_nearest_raises_when_every_solution_violates_the_limits():
    tiny = JointLimits(position_lower=(-0.01,) * 6, position_upper=(0.01,) * 6)
    with pytest.raises(IKError, match="violate the joint position limits"):
        kin.ik_nearest(kin.fk(np.array([1.0, -1.0, 1.0, -1.0, 1.0, 1.0])), np.zeros(6), limits=tiny)


@pytest.mark.parametrize("position", [(1.0, 0.0, 0.3), (0.0, 0.0, 0.9), (0.05, 0.0, 0.15)])
def test_unreachable_pose_raises_ik_error(position):
    T = np.eye(4)
    T[:3, 3] = position
    assert kin.ik_all(T).shape == (0, 6)
    with pytest.raises(IKError, match="out of the arm's reach") as info:
        kin.ik_nearest(T, np.zeros(6))
    assert isinstance(info.value, ValueError)


def test_non_finite_or_malformed_input_raises_value_error():
    T = kin.fk(np.zeros(6))
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="T must be finite"):
        kin.ik_nearest(bad, np.zeros(6))
    with pytest.raises(ValueError, match="q_ref must be finite"):
        kin.ik_nearest(T, [0, 0, np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="q must be finite"):
        kin.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        kin.fk(np.zeros(5))
    with pytest.raises(ValueError, match="proper rotation"):
        kin.ik_all(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="proper rotation"):
        kin.ik_all(np.diag([-1.0, 1.0, 1.0, 1.0]))  # a reflection
    with pytest.raises(ValueError, match="last row"):
        kin.ik_all(np.ones((4, 4)))


def test_dh_params_validation_and_structure():
    with pytest.raises(ValueError, match="d must have shape"):
        kin.DHParams(d=(0.1, 0.0))
    with pytest.raises(ValueError, match="alpha must be finite"):
        kin.DHParams(alpha=(np.nan,) * 6)
    assert kin.UR3.ur_structure
    other = kin.DHParams(alpha=(0.0,) * 6)
    assert not other.ur_structure
    kin.fk(np.zeros(6), other)  # FK works for any DH chain
    with pytest.raises(ValueError, match="UR joint structure"):
        kin.ik_all(np.eye(4), other)


def test_ik_works_for_another_ur_model():
    ur5 = kin.DHParams(d=(0.089159, 0, 0, 0.10915, 0.09465, 0.0823), a=(0, -0.425, -0.39225, 0, 0, 0))
    for q in random_configs(20, seed=3):
        T = kin.fk(q, ur5)
        for s in kin.ik_all(T, ur5):
            np.testing.assert_allclose(kin.fk(s, ur5), T, atol=1e-9)


@pytest.mark.parametrize("point", [None, (0.01, -0.02, 0.12)])
def test_jacobian_matches_finite_differences(point):
    q = np.array([0.3, -1.1, 1.4, -0.9, 0.8, -0.4])
    J = kin.jacobian(q, point_in_flange=point)
    offset = np.zeros(3) if point is None else np.asarray(point)

    def tool_point(qq):
        T = kin.fk(qq)
        return T[:3, 3] + T[:3, :3] @ offset

    h = 1e-6
    R = kin.fk(q)[:3, :3]
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        np.testing.assert_allclose(J[:3, i], (tool_point(q + dq) - tool_point(q - dq)) / (2 * h), atol=1e-8)
        # Angular velocity: skew(w) = dR/dq R^T.
        W = (kin.fk(q + dq)[:3, :3] - kin.fk(q - dq)[:3, :3]) / (2 * h) @ R.T
        np.testing.assert_allclose(J[3:, i], (W[2, 1], W[0, 2], W[1, 0]), atol=1e-8)


def test_joint_rates_realise_the_twist():
    q = np.array([0.3, -1.1, 1.4, -0.9, 0.8, -0.4])
    twist = np.array([0.01, -0.02, 0.03, 0.0, 0.0, 0.0])
    qd = kin.joint_rates(q, twist, damping=0.0)
    np.testing.assert_allclose(kin.jacobian(q) @ qd, twist, atol=1e-12)
    with pytest.raises(ValueError, match="damping"):
        kin.joint_rates(q, twist, damping=-1.0)


def test_tool_transform_helpers_round_trip():
    rng = np.random.default_rng(5)
    T_flange_tool = np.eye(4)
    T_flange_tool[:3, :3] = random_rotation(rng)
    T_flange_tool[:3, 3] = (0.0, 0.01, 0.13)
    q = np.array([0.2, -1.3, 1.5, -1.8, -1.5, 0.1])
    T_base_flange = kin.fk(q)
    T_base_tool = kin.tool_from_flange(T_base_flange, T_flange_tool)
    np.testing.assert_allclose(kin.flange_from_tool(T_base_tool, T_flange_tool), T_base_flange, atol=1e-14)
    np.testing.assert_allclose(kin.transform_inverse(T_base_tool) @ T_base_tool, np.eye(4), atol=1e-14)
    # IK for a probe-face target lands the probe face on the target.
    q_ik = kin.ik_nearest(kin.flange_from_tool(T_base_tool, T_flange_tool), q)
    np.testing.assert_allclose(kin.tool_from_flange(kin.fk(q_ik), T_flange_tool), T_base_tool, atol=1e-9)


def test_quaternion_pose_round_trip():
    rng = np.random.default_rng(11)
    rotations = [random_rotation(rng) for _ in range(50)]
    rotations += [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])]
    for R in rotations:
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = rng.normal(size=3)
        position, quat = kin.pose_from_transform(T)
        assert quat[3] >= 0.0 and np.linalg.norm(quat) == pytest.approx(1.0)
        np.testing.assert_allclose(kin.transform_from_pose(position, quat), T, atol=1e-14)
    # PyBullet order (x, y, z, w): a quarter turn about z.
    Tz = kin.transform_from_pose((0, 0, 0), (0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)))
    np.testing.assert_allclose(Tz[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    with pytest.raises(ValueError, match="quaternion_xyzw"):
        kin.transform_from_pose((0, 0, 0), (0, 0, 0, 0))
