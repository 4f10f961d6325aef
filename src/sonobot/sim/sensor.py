"""The simulated 6-axis force/torque sensor between the UR3's flange and the probe.

Frames. PyBullet's joint force-torque sensor on the fixed joint ``ft_probe_joint``
(parent ``ft_sensor_link``, child ``probe_link``) gives the force (N) and torque (N·m) of
the sensor on the probe, in the probe link frame, about the joint (the sensor's measuring
plane). The probe link frame is the probe-face frame (z out of the tissue) rotated by pi
about its x axis. :class:`FTSensor` rotates the reading into the world frame, adds the
probe's weight so that it reads what the probe applies ON the environment (pressing
straight down gives a negative z force), then the configured bias and noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from sonobot.control._validate import in_range

_FLIP_YZ = np.array([1.0, -1.0, -1.0])[None, :]  # columns y, z negated: R @ Rx(pi)


@dataclass(frozen=True)
class SensorConfig:
    """The 6-axis force/torque sensor between flange and probe."""

    force_noise_std: float = 0.0
    """Gaussian noise std (N) added to each force component."""
    torque_noise_std: float = 0.0
    """Gaussian noise std (N·m) added to each torque component."""
    force_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Constant bias (N, world frame) added to the force reading."""

    def __post_init__(self) -> None:
        in_range(self.force_noise_std, "SensorConfig.force_noise_std", 0.0, 10.0)
        in_range(self.torque_noise_std, "SensorConfig.torque_noise_std", 0.0, 1.0)
        if len(self.force_bias) != 3 or not all(math.isfinite(b) and abs(b) <= 20 for b in self.force_bias):
            raise ValueError(f"SensorConfig.force_bias must be 3 finite values within ±20 N, got {self.force_bias!r}")


class FTSensor:
    """The F/T sensor of one world's robot, read together with the probe-face pose.

    `client` is the world's BulletClient (not owned); `robot` the arm's body id;
    `ft_joint` the fixed joint between sensor and probe (its sensor is enabled here);
    `face_link` the probe-face link; `probe_mass` (kg) what the sensor carries below it;
    `gravity` (m/s², along world −z). Noise is drawn from the generator passed to each read
    (the world's), so a seeded world reads the same noise.
    """

    def __init__(self, client: bullet_client.BulletClient, robot: int, ft_joint: int, face_link: int,
                 probe_mass: float, gravity: float, config: SensorConfig) -> None:
        self.client = client
        self._cid = client._client  # the read is a hot path: pybullet directly with it (no wrapper overhead)
        self.robot, self.ft_joint, self.face_link = robot, ft_joint, face_link
        self.config = config
        self._weight = np.array([0.0, 0.0, -probe_mass * gravity])
        """The probe's weight (N, world frame)."""
        self._bias = np.asarray(config.force_bias, dtype=float)
        self._weight_bias = tuple(zip(self._weight.tolist(), self._bias.tolist()))  # per axis, for read_force
        client.enableJointForceTorqueSensor(robot, ft_joint, True)

    def read(self, rng: np.random.Generator, with_torque: bool = True) -> tuple:
        """(force, torque, face position, face rotation): force (N) and torque (N·m) that the
        probe applies on the environment, world frame, with bias and noise; the probe-face
        centre (m, world frame) and rotation (3x3, z out of the tissue). Without
        `with_torque` the torque is None, but its noise is drawn all the same, so either
        read leaves `rng` in the same state."""
        cid = self._cid
        rf = p.getJointState(self.robot, self.ft_joint, physicsClientId=cid)[2]
        ls = p.getLinkState(self.robot, self.face_link, computeForwardKinematics=True, physicsClientId=cid)
        R_face = np.array(p.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
        R = R_face * _FLIP_YZ  # probe link frame = face frame rotated by pi about x
        # static balance: f_sensor_on_probe + m g + f_env_on_probe = 0; report f_probe_on_env = -f_env_on_probe
        force = R @ rf[:3] + self._weight + self._bias
        sc = self.config
        if sc.force_noise_std:
            force += rng.normal(0.0, sc.force_noise_std, 3)
        torque = None
        if with_torque:
            torque = R @ rf[3:]
            if sc.torque_noise_std:
                torque += rng.normal(0.0, sc.torque_noise_std, 3)
        elif sc.torque_noise_std:
            rng.normal(0.0, sc.torque_noise_std, 3)  # the draw a read with torque makes
        return force, torque, np.array(ls[4]), R_face

    def read_force(self, rng: np.random.Generator) -> tuple[list[float], tuple[float, float, float]]:
        """:meth:`read` without the torque and the face rotation, as plain floats for the control
        loop: (force (N, world frame) as a list, probe-face centre (m, world frame) as a tuple).
        The same values and the same draws from `rng` as ``read(rng, with_torque=False)``."""
        cid, sc = self._cid, self.config
        _, r1, r2 = rf = p.getJointState(self.robot, self.ft_joint, physicsClientId=cid)[2][:3]
        ls = p.getLinkState(self.robot, self.face_link, computeForwardKinematics=True, physicsClientId=cid)
        # R_face @ (rf with y, z negated) is (R_face * _FLIP_YZ) @ rf exactly: negation commutes with the rounding
        f0, f1, f2 = (np.array(p.getMatrixFromQuaternion(ls[5])).reshape(3, 3) @ np.array((rf[0], -r1, -r2))).tolist()
        w0, w1, w2 = self._weight_bias
        force = [f0 + w0[0] + w0[1], f1 + w1[0] + w1[1], f2 + w2[0] + w2[1]]
        if sc.force_noise_std:
            n0, n1, n2 = rng.normal(0.0, sc.force_noise_std, 3).tolist()
            force = [force[0] + n0, force[1] + n1, force[2] + n2]
        if sc.torque_noise_std:
            rng.normal(0.0, sc.torque_noise_std, 3)
        return force, ls[4]
