"""UR3 kinematics in pure numpy: forward kinematics, geometric Jacobian, analytic IK.

The paper (Section II-C) maps the admittance position correction to joint space with
the arm's inverse kinematics and Jacobian (Eq. 11, "the IK and ID model of the UR3
robot is referenced from [45]"). This module provides those pieces for the standard
Denavit-Hartenberg model of the UR family,

    T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i),    T_base_flange = T_1 T_2 ... T_6,

and the closed-form inverse of Hawkins (2013), "Analytic inverse kinematics for the
Universal Robots UR-5/UR-10 arms", which holds for every arm with the UR joint
structure (joints 2-4 parallel, a non-spherical wrist with offsets d4, d5, d6).

Frames: "base" is the DH base frame of the arm (z up along joint 1, the frame
``base`` of ur_description, which is ``base_link`` turned by pi about z); "flange" is
DH frame 6 (``tool0`` in ur_description: z out of the flange face). All positions are
in metres, all angles in radians, all transforms are 4x4 homogeneous matrices mapping
coordinates in the child frame to the parent frame (``T_parent_child``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sonobot.control._validate import finite_array, finite_scalar, float_tuple
from sonobot.control.limits import UR3_LIMITS, JointLimits, Vector6

_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi

# Below this |sin(q5)| the wrist is singular (joints 4 and 6 aligned): q6 is free.
_WRIST_SINGULAR_SIN = 1e-10
# Slack on the reach tests (squared lengths / cosines) so that poses computed by fk at the
# boundary of the workspace still solve despite round-off.
_REACH_SLACK = 1e-12
# Largest accepted deviation of the rotation block of a pose from orthonormality.
_ORTHONORMAL_TOL = 1e-6
_EYE3 = np.eye(3)
_EYE6 = np.eye(6)


class IKError(ValueError):
    """No inverse-kinematics solution exists (pose out of reach or all solutions outside the limits)."""


@dataclass(frozen=True)
class DHParams:
    """Standard Denavit-Hartenberg parameters of a 6-joint arm (UR3 defaults).

    Link i transform: ``Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``. Defaults are the UR3
    values published by Universal Robots.
    """

    d: Vector6 = (0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819)
    """Link offsets d_i (m) along the previous z axis."""

    a: Vector6 = (0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0)
    """Link lengths a_i (m) along the new x axis (UR convention: a2, a3 negative)."""

    alpha: Vector6 = (_HALF_PI, 0.0, 0.0, _HALF_PI, -_HALF_PI, 0.0)
    """Link twists alpha_i (rad) about the new x axis."""

    ur_structure: bool = field(init=False, repr=False, compare=False)
    """Derived: whether the parameters have the UR joint structure the analytic IK needs
    (alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), d2 = d3 = 0, a1 = a4 = a5 = a6 = 0, a2 != 0, a3 != 0)."""

    def __post_init__(self) -> None:
        d = float_tuple(self.d, "d", 6)
        a = float_tuple(self.a, "a", 6)
        alpha = float_tuple(self.alpha, "alpha", 6)
        object.__setattr__(self, "d", d)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "alpha", alpha)
        ur = (
            np.allclose(alpha, (_HALF_PI, 0.0, 0.0, _HALF_PI, -_HALF_PI, 0.0), rtol=0.0, atol=1e-12)
            and d[1] == d[2] == 0.0
            and a[0] == a[3] == a[4] == a[5] == 0.0
            and 0.0 not in (a[1], a[2])
        )
        object.__setattr__(self, "ur_structure", bool(ur))


UR3 = DHParams()
"""DH model of the UR3."""


# ---------------------------------------------------------------------------------------
# Homogeneous-transform helpers
# ---------------------------------------------------------------------------------------


def transform_inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform ``T_a_b`` (4x4), i.e. ``T_b_a``, without a general matrix inverse."""
    T = finite_array(T, "T", shape=(4, 4))
    R = T[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def tool_from_flange(T_base_flange: np.ndarray, T_flange_tool: np.ndarray) -> np.ndarray:
    """Pose of the tool (probe face) given the flange pose: ``T_base_tool = T_base_flange @ T_flange_tool``.

    Args:
        T_base_flange: 4x4 flange pose in the base (or world) frame, metres.
        T_flange_tool: 4x4 fixed pose of the probe face in the flange frame, metres.
    """
    return finite_array(T_base_flange, "T_base_flange", (4, 4)) @ finite_array(
        T_flange_tool, "T_flange_tool", (4, 4)
    )


def flange_from_tool(T_world_tool: np.ndarray, T_flange_tool: np.ndarray) -> np.ndarray:
    """Flange pose that puts the tool (probe face) at ``T_world_tool``.

    ``T_world_flange = T_world_tool @ inv(T_flange_tool)``. Pass the result, expressed in
    the arm's base frame, to :func:`ik_nearest` to ask IK for a desired probe-face pose.

    Args:
        T_world_tool: 4x4 desired probe-face pose in the world (or base) frame, metres.
        T_flange_tool: 4x4 fixed pose of the probe face in the flange frame, metres.
    """
    return finite_array(T_world_tool, "T_world_tool", (4, 4)) @ transform_inverse(T_flange_tool)


def transform_from_pose(position: np.ndarray, quaternion_xyzw: np.ndarray) -> np.ndarray:
    """4x4 transform from a position (x, y, z) in metres and a unit quaternion (x, y, z, w).

    The quaternion order is PyBullet's; it is normalised here and must not be zero.
    """
    p = finite_array(position, "position", (3,))
    quat = finite_array(quaternion_xyzw, "quaternion_xyzw", (4,))
    norm = float(np.linalg.norm(quat))
    if norm < 1e-9:
        raise ValueError(f"quaternion_xyzw must have non-zero norm, got {quat.tolist()}")
    x, y, z, w = quat / norm
    T = np.eye(4)
    T[:3, :3] = (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )
    T[:3, 3] = p
    return T


def pose_from_transform(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position (x, y, z) in metres and unit quaternion (x, y, z, w), w >= 0, of a 4x4 transform."""
    T = finite_array(T, "T", (4, 4))
    R = T[:3, :3]
    # Shepperd's method: pivot on the largest of (trace, R00, R11, R22) for accuracy.
    diag = np.array([R[0, 0], R[1, 1], R[2, 2]])
    k = int(np.argmax(diag))
    trace = float(diag.sum())
    if trace >= diag[k]:
        w = 0.5 * math.sqrt(max(1.0 + trace, 0.0))
        quat = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1], 4.0 * w * w]) / (4.0 * w)
    else:
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[m, m], 0.0))
        quat = np.empty(4)
        quat[i] = 0.25 * s
        quat[j] = (R[j, i] + R[i, j]) / s
        quat[m] = (R[m, i] + R[i, m]) / s
        quat[3] = (R[m, j] - R[j, m]) / s
    quat /= np.linalg.norm(quat)
    if quat[3] < 0.0:
        quat = -quat
    return T[:3, 3].copy(), quat


# ---------------------------------------------------------------------------------------
# Forward kinematics and Jacobian
# ---------------------------------------------------------------------------------------


def _joint_vector(q: np.ndarray, name: str = "q") -> np.ndarray:
    return finite_array(q, name, shape=(6,))


def _link_transforms(q: np.ndarray, dh: DHParams) -> np.ndarray:
    """The six link transforms T_{i-1,i} as a (6, 4, 4) array."""
    cq, sq = np.cos(q), np.sin(q)
    alpha = np.asarray(dh.alpha)
    ca, sa = np.cos(alpha), np.sin(alpha)
    a, d = np.asarray(dh.a), np.asarray(dh.d)
    links = np.zeros((6, 4, 4))
    links[:, 0, 0] = cq
    links[:, 0, 1] = -sq * ca
    links[:, 0, 2] = sq * sa
    links[:, 0, 3] = a * cq
    links[:, 1, 0] = sq
    links[:, 1, 1] = cq * ca
    links[:, 1, 2] = -cq * sa
    links[:, 1, 3] = a * sq
    links[:, 2, 1] = sa
    links[:, 2, 2] = ca
    links[:, 2, 3] = d
    links[:, 3, 3] = 1.0
    return links


def fk_all(q: np.ndarray, dh: DHParams = UR3) -> np.ndarray:
    """Poses of every DH frame in the base frame.

    Args:
        q: joint angles (rad), shape (6,).
        dh: DH model.

    Returns:
        Array of shape (7, 4, 4); ``frames[i]`` is ``T_base_i`` (``frames[0]`` is the
        identity, ``frames[6]`` the flange / tool0). Translations in metres.
    """
    links = _link_transforms(_joint_vector(q), dh)
    frames = np.empty((7, 4, 4))
    frames[0] = np.eye(4)
    for i in range(6):
        frames[i + 1] = frames[i] @ links[i]
    return frames


def fk(q: np.ndarray, dh: DHParams = UR3) -> np.ndarray:
    """Flange (tool0) pose ``T_base_flange`` (4x4, metres) for joint angles ``q`` (rad, shape (6,))."""
    return fk_all(q, dh)[6]


def jacobian(q: np.ndarray, dh: DHParams = UR3, point_in_flange: np.ndarray | None = None) -> np.ndarray:
    """Geometric Jacobian (6x6) in the base frame, linear rows first.

    ``[v; w] = J(q) @ qdot`` where ``v`` (m/s) is the linear velocity of a point fixed to
    the flange and ``w`` (rad/s) the angular velocity of the flange, both in base
    coordinates.

    Args:
        q: joint angles (rad), shape (6,).
        dh: DH model.
        point_in_flange: the point (x, y, z) in metres, flange frame, whose velocity the
            linear rows give (e.g. the probe face); ``None`` means the flange origin.
    """
    frames = fk_all(q, dh)
    axes = frames[:6, :3, 2]
    origins = frames[:6, :3, 3]
    end = frames[6, :3, 3]
    if point_in_flange is not None:
        end = end + frames[6, :3, :3] @ finite_array(point_in_flange, "point_in_flange", (3,))
    J = np.empty((6, 6))
    J[:3] = np.cross(axes, end - origins).T
    J[3:] = axes.T
    return J


def joint_rates(
    q: np.ndarray,
    twist: np.ndarray,
    dh: DHParams = UR3,
    point_in_flange: np.ndarray | None = None,
    damping: float = 1e-3,
) -> np.ndarray:
    """Joint rates that realise a Cartesian velocity (Eq. 11, damped least squares).

    Solves ``min |J qdot - twist|^2 + damping^2 |qdot|^2``, i.e.
    ``qdot = J^T (J J^T + damping^2 I)^-1 twist``, which equals ``J^-1 twist`` away from
    singularities and stays bounded near them. (The paper prints Eq. 11 as
    ``qdot = J^T xdot``.)

    Args:
        q: joint angles (rad), shape (6,).
        twist: desired (vx, vy, vz, wx, wy, wz) in m/s and rad/s, base frame, of the point
            ``point_in_flange`` and of the flange.
        dh: DH model.
        point_in_flange: see :func:`jacobian`.
        damping: damping factor (m/s per rad/s scale), >= 0.

    Returns:
        Joint rates (rad/s), shape (6,).
    """
    twist = finite_array(twist, "twist", (6,))
    lam = finite_scalar(damping, "damping", low=0.0)
    J = jacobian(q, dh, point_in_flange)
    return J.T @ np.linalg.solve(J @ J.T + lam * lam * _EYE6, twist)


# ---------------------------------------------------------------------------------------
# Analytic inverse kinematics
# ---------------------------------------------------------------------------------------


def _checked_pose(T: np.ndarray) -> np.ndarray:
    T = finite_array(T, "T", shape=(4, 4))
    (r00, r01, r02, _), (r10, r11, r12, _), (r20, r21, r22, _), last = T.tolist()
    if last != [0.0, 0.0, 0.0, 1.0]:
        raise ValueError(f"T must be a homogeneous transform with last row (0, 0, 0, 1), got {last}")
    R = T[:3, :3]
    err = float(np.abs(R.T @ R - _EYE3).max())
    det = r00 * (r11 * r22 - r12 * r21) - r01 * (r10 * r22 - r12 * r20) + r02 * (r10 * r21 - r11 * r20)
    if err > _ORTHONORMAL_TOL or det < 0.0:
        raise ValueError(
            f"T rotation block must be a proper rotation (orthonormal within {_ORTHONORMAL_TOL}, det +1); "
            f"max |R^T R - I| = {err:.3g}, det = {det:.3g}"
        )
    return T


def _wrap(angles: np.ndarray) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return (angles + math.pi) % _TWO_PI - math.pi


def ik_all(T: np.ndarray, dh: DHParams = UR3, q6_if_singular: float = 0.0) -> np.ndarray:
    """All analytic IK solutions for a flange pose (Hawkins 2013).

    Args:
        T: desired flange (tool0) pose ``T_base_flange``, 4x4, metres, base frame.
        dh: DH model with the UR joint structure (``dh.ur_structure``).
        q6_if_singular: value (rad) given to q6 where the wrist is singular
            (sin q5 = 0, joints 4 and 6 aligned, so only q4 + q6 is determined).

    Returns:
        Array of shape (k, 6), k in 0..8, each row joint angles (rad) wrapped to
        [-pi, pi). ``k = 0`` when the pose is out of reach. Rows are ordered by
        shoulder branch (q1), then wrist branch (sign of sin q5), then elbow branch
        (sign of sin q3).

    Raises:
        ValueError: if ``T`` is not a finite rigid transform or ``dh`` lacks the UR structure.
    """
    # Scalar `math` on the 2 x 2 x 2 branches: with only 2-8 values per quantity, numpy's
    # per-call overhead dominates (a broadcast version measured 74 us against 18 us here).
    if not dh.ur_structure:
        raise ValueError(f"dh must have the UR joint structure for the analytic IK, got {dh}")
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = _checked_pose(T).tolist()
    d1, _, _, d4, d5, d6 = dh.d
    a2, a3 = dh.a[1], dh.a[2]

    # Wrist centre p5 (origin of frame 5): back off d6 along the flange z axis.
    p5x, p5y, p5z = px - d6 * r02, py - d6 * r12, pz - d6 * r22
    reach2 = p5x * p5x + p5y * p5y - d4 * d4
    if reach2 < -_REACH_SLACK:
        return np.empty((0, 6))
    h = math.sqrt(max(reach2, 0.0))
    phi = math.atan2(p5y, p5x)
    solutions = []
    for shoulder in (h, -h):
        # q1: the joint-2..4 axis n1 = (sin q1, -cos q1, 0) must satisfy n1 . p5 = d4.
        q1 = phi + math.atan2(d4, shoulder)
        c1, s1 = math.cos(q1), math.sin(q1)
        # n1 in flange coordinates is (s5 c6, -s5 s6, c5); u = x1 = (c1, s1, 0) in flange coordinates.
        nx, ny, nz = s1 * r00 - c1 * r10, s1 * r01 - c1 * r11, s1 * r02 - c1 * r12
        ux, uy, uz = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        p5_x1 = c1 * p5x + s1 * p5y
        sin5_abs = math.hypot(nx, ny)
        for wrist in (1.0, -1.0):
            s5 = wrist * sin5_abs
            q5 = math.atan2(s5, nz)
            q6 = q6_if_singular if sin5_abs < _WRIST_SINGULAR_SIN else math.atan2(-wrist * ny, wrist * nx)
            c6, s6 = math.cos(q6), math.sin(q6)
            # Frame 4 in flange coordinates: x4 = (c5 c6, -c5 s6, -s5), z4 = (-s6, -c6, 0).
            w0, w1, w2 = nz * c6, -nz * s6, -s5
            q234 = math.atan2(w0 * r20 + w1 * r21 + w2 * r22, w0 * ux + w1 * uy + w2 * uz)
            # Planar 2R problem (joints 2, 3) for the origin o4 = p5 - d5 z4, in frame 1
            # (origin (0, 0, d1), axes x1 and y1 = base z).
            x = p5_x1 + d5 * (s6 * ux + c6 * uy)
            y = p5z + d5 * (s6 * r20 + c6 * r21) - d1
            c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            if abs(c3) > 1.0 + _REACH_SLACK:
                continue
            c3 = min(1.0, max(-1.0, c3))
            sin3_abs = math.sqrt(1.0 - c3 * c3)
            to_wrist = math.atan2(y, x)
            for s3 in (sin3_abs, -sin3_abs):
                q3 = math.atan2(s3, c3)
                q2 = to_wrist - math.atan2(a3 * s3, a2 + a3 * c3)
                solutions.append((q1, q2, q3, q234 - q2 - q3, q5, q6))
    return _wrap(np.array(solutions).reshape(-1, 6))


def _nearest_branch(sols: np.ndarray, q_ref: np.ndarray, limits: JointLimits) -> tuple[np.ndarray, np.ndarray]:
    """Shift each angle by a multiple of 2*pi to the value nearest ``q_ref`` inside ``limits``.

    Returns the shifted solutions and a mask of the rows that lie inside the limits.
    """
    lower, upper = limits.lower_array, limits.upper_array
    shifted = sols + _TWO_PI * np.round((q_ref - sols) / _TWO_PI)
    shifted -= _TWO_PI * (shifted > upper)
    shifted += _TWO_PI * (shifted < lower)
    inside = ((shifted >= lower) & (shifted <= upper)).all(axis=1)
    return shifted, inside


def ik_nearest(
    T: np.ndarray,
    q_ref: np.ndarray,
    dh: DHParams = UR3,
    limits: JointLimits = UR3_LIMITS,
) -> np.ndarray:
    """The IK solution closest to ``q_ref`` (for continuous joint trajectories).

    Every analytic solution is moved to its 2*pi-branch nearest ``q_ref`` joint by joint
    (staying inside ``limits``); the one with the smallest Euclidean joint distance to
    ``q_ref`` is returned. At a wrist singularity q6 is kept at ``q_ref[5]``.

    Args:
        T: desired flange (tool0) pose ``T_base_flange``, 4x4, metres, base frame
            (use :func:`flange_from_tool` for a probe-face target).
        q_ref: reference joint angles (rad), shape (6,), usually the current joints.
        dh: DH model with the UR joint structure.
        limits: joint position limits the answer must respect.

    Returns:
        Joint angles (rad), shape (6,).

    Raises:
        IKError: if the pose is out of reach or every solution violates the limits.
        ValueError: if ``T`` or ``q_ref`` is malformed or non-finite.
    """
    q_ref = _joint_vector(q_ref, "q_ref")
    sols = ik_all(T, dh, q6_if_singular=float(q_ref[5]))
    if sols.shape[0] == 0:
        position = np.round(np.asarray(T, dtype=np.float64)[:3, 3], 4).tolist()
        raise IKError(f"flange pose at {position} m (base frame) is out of the arm's reach: no IK solution")
    shifted, inside = _nearest_branch(sols, q_ref, limits)
    if not inside.any():
        raise IKError(f"all {sols.shape[0]} IK solutions violate the joint position limits")
    dist = np.where(inside, np.sum((shifted - q_ref) ** 2, axis=1), np.inf)
    return shifted[int(np.argmin(dist))]
