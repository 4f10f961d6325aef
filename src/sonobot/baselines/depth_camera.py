"""Scene-reconstruction baseline: a calibrated depth camera, a known phantom model, position control.

The paper compares its RL system with a conventional pipeline built on a calibrated
Ensenso N35 stereo camera (Section III-B): reconstruct the scene, find the target surface
point, move the probe there and press. This module is that pipeline in the simulator,
with no learning:

1. **Sensor** (:class:`DepthCamera`): metric depth from the World's own scene camera pose
   (so the same occluder blocks it), at the sensor's own resolution, through a stereo /
   structured-light noise model (:func:`simulate_depth_noise`): Gaussian depth noise whose
   std grows with distance (σ = σ0 + k·z²), no measurement at depth discontinuities (stereo
   matching fails where two surfaces at different depths overlap) and random dropout.
   Intrinsics and extrinsics are known (:class:`CameraCalibration`, from the World's
   OpenGL matrices): the baseline uses the calibration that the RGB learning pipeline
   does without.
2. **Segmentation** (:func:`segment_phantom`): the world-frame cloud, minus the table
   (a height band above z = 0), points outside the work area, and the robot's own probe
   (masked around the probe position the robot knows from its kinematics); the largest
   connected region of the depth image (with the fragments an occluder splits off it).
3. **Model fit** (:func:`fit_phantom_pose`): the phantom's shape and size are known
   (:class:`~sonobot.sim.phantoms.PhantomSpec`), its pose (x, y, yaw) on the table is not.
   Robust least squares of the model's signed distance at the points, started from the
   centroid and principal axis of the cloud's top layer.
4. **Target**: the surface point above the lesion, from the fitted model
   (:func:`reconstruct` returns a :class:`Reconstruction` with quality figures and an
   ``ok`` flag: a scan is trusted with enough points, enough inliers, a yaw near the
   known placement, and a pose the points pin down, judged by the target's std
   propagated from the fit's covariance).
5. **Controller** (:class:`DepthCameraBaseline`): D2F (``action_mode="position"``)
   displacement increments: fly above the estimated target, descend, press to a preset
   depth below the reconstructed surface, with a force guard.

Steps 2-4 (a function of the points alone) live in :mod:`sonobot.baselines.reconstruction`
and are re-exported here; this module is the sensor and the controller.

Frames: world (origin at the robot base on the table top, z up, metres); the OpenCV
camera frame (x right, y down, z forward) for the calibration; pixel indices (column,
row) from the top-left corner.

>>> import numpy as np
>>> cfg = DepthNoiseConfig(dropout=0.0)
>>> out = simulate_depth_noise(np.full((4, 4), 0.5, np.float32), cfg, np.random.default_rng(0))
>>> out.shape, bool(np.isfinite(out).all())
((4, 4), True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from sonobot.baselines.reconstruction import (
    PoseFit,
    Reconstruction,
    ReconstructionConfig,
    _check,
    fit_phantom_pose,
    model_signed_distance,
    reconstruct,
    segment_phantom,
)
from sonobot.sim.phantoms import PhantomSpec, yaw_symmetry

RENDER_PIXEL_OFFSET = (0.0, 1.0)
"""Where PyBullet's TinyRenderer samples pixel (col, row): at (col + 0.0, row + 1.0) pixels
from the image's top-left corner (it rasterizes at integer coordinates with rows flipped),
not at the pixel centre (col + 0.5, row + 0.5). Measured against ray casts through the
pixels (phantom scene, 64-160 px, offsets searched in 0.1 px steps): 89% of the pixels
agree within 0.1 mm (the rest are silhouette pixels); at the pixel centres the phantom's
walls come out shifted by ~1 mm. The sensor's "calibration" of the renderer."""


# ---------------------------------------------------------------------------- configs
@dataclass(frozen=True)
class DepthNoiseConfig:
    """Noise model of a stereo / structured-light depth sensor (defaults: a good industrial
    stereo camera like the N35 at about half a metre: ~1 mm depth noise at 0.55 m)."""

    sigma_0: float = 0.0005
    """Depth noise std (m) at zero range: the distance-independent part of σ(z) = σ0 + k·z²."""
    sigma_z2: float = 0.002
    """k of σ(z) = σ0 + k·z² (1/m): stereo triangulation error grows with the square of the
    range z (m). Default: σ = 0.5 + 0.6 mm at the phantom (z ≈ 0.55 m)."""
    edge_threshold: float = 0.01
    """Depth jump (m) between 4-neighbour pixels that marks a discontinuity: no measurement
    there (stereo matching fails where two surfaces at different depths overlap)."""
    edge_width: int = 1
    """Pixels removed on either side of a discontinuity (dilation of the edge mask, >= 0)."""
    dropout: float = 0.02
    """Fraction of the remaining pixels missing at random (low texture, specular spots), in [0, 1)."""
    min_range: float = 0.15
    """Closest measurable depth (m); nearer pixels are missing."""
    max_range: float = 1.5
    """Farthest measurable depth (m); farther pixels (e.g. the floor) are missing."""

    def __post_init__(self) -> None:
        _check("DepthNoiseConfig.sigma_0", self.sigma_0, 0.0, 0.05)
        _check("DepthNoiseConfig.sigma_z2", self.sigma_z2, 0.0, 0.1)
        _check("DepthNoiseConfig.edge_threshold", self.edge_threshold, 1e-4, 1.0)
        _check("DepthNoiseConfig.edge_width", self.edge_width, 0, 10, integer=True)
        _check("DepthNoiseConfig.dropout", self.dropout, 0.0, 0.99)
        _check("DepthNoiseConfig.min_range", self.min_range, 0.0, 10.0)
        _check("DepthNoiseConfig.max_range", self.max_range, self.min_range + 1e-3, 100.0)

    def sigma(self, z):
        """Depth noise std (m) at range `z` (m); vectorized."""
        z = np.asarray(z, dtype=np.float64)
        return self.sigma_0 + self.sigma_z2 * z * z


@dataclass(frozen=True)
class DepthCameraConfig:
    """The calibrated depth sensor: resolution and noise. Its pose and field of view are the
    World's scene camera's (the sensor sits where the RGB camera is)."""

    width: int = 160
    """Depth image width (pixels); the height follows the scene camera's aspect ratio.
    160 px gives ~2.9 mm per pixel at the phantom (default camera, 45° field of view)."""
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    """Depth noise, edge and dropout model."""

    def __post_init__(self) -> None:
        _check("DepthCameraConfig.width", self.width, 16, 1024, integer=True)
        if not isinstance(self.noise, DepthNoiseConfig):
            raise ValueError(f"DepthCameraConfig.noise must be a DepthNoiseConfig, got {type(self.noise).__name__}")


@dataclass(frozen=True)
class DepthBaselineConfig:
    """The scene-reconstruction baseline: sensor, reconstruction, and the position-control plan."""

    camera: DepthCameraConfig = field(default_factory=DepthCameraConfig)
    """The depth sensor."""
    reconstruction: ReconstructionConfig = field(default_factory=ReconstructionConfig)
    """Segmentation and model fit."""
    rescan_period_s: float | None = 0.5
    """Re-reconstruct every this many seconds (simulated time) until the probe touches the
    phantom, using the latest trusted estimate; None scans only at the start of the episode.
    Default 0.5 s: a conventional system that keeps its scene model current during the
    ~5 s approach (a moved phantom is followed); once pressing, the target is frozen (the
    probe and arm hide the surface around it). A failed scan is retried every step until
    one is trusted; the robot holds still meanwhile."""
    hover_height: float = 0.02
    """Height (m) above the reconstructed surface point that the approach flies to."""
    xy_tolerance: float = 0.002
    """Horizontal distance (m) to the target below which the descent starts."""
    approach_speed: float = 0.025
    """Probe speed (m/s) of the flight to the hover point (the commanded limit is 0.027)."""
    descent_speed: float = 0.01
    """Probe speed (m/s) from the hover point down to the surface."""
    press_speed: float = 0.004
    """Probe speed (m/s) once touching, down to the press depth."""
    press_depth: float = 0.004
    """Preset depth (m) below the reconstructed surface the probe is pressed to (4 mm: the
    paper's ~12 N on a 3 N/mm phantom; softer phantoms get less force, stiffer ones meet
    the force guard)."""
    force_limit: float = 15.0
    """Force guard (N): at or above this normal force the probe stops pressing deeper."""
    backoff_margin: float = 2.0
    """Above force_limit + this (N) the probe backs off upward at press_speed."""
    contact_force: float = 0.5
    """Normal force (N) above which the probe counts as touching (as does the env's in_contact, read from the F/T force)."""
    servo_gain: float = 0.5
    """Fraction of the remaining position error (measured probe position) commanded per step,
    before the speed bound: the increments fade out near a goal instead of overshooting."""

    def __post_init__(self) -> None:
        if not isinstance(self.camera, DepthCameraConfig):
            raise ValueError(f"DepthBaselineConfig.camera must be a DepthCameraConfig, got {type(self.camera).__name__}")
        if not isinstance(self.reconstruction, ReconstructionConfig):
            raise ValueError(f"DepthBaselineConfig.reconstruction must be a ReconstructionConfig, got {type(self.reconstruction).__name__}")
        if self.rescan_period_s is not None:
            _check("DepthBaselineConfig.rescan_period_s", self.rescan_period_s, 0.0, 600.0)
        _check("DepthBaselineConfig.hover_height", self.hover_height, 0.0, 0.2)
        _check("DepthBaselineConfig.xy_tolerance", self.xy_tolerance, 1e-4, 0.05)
        for name in ("approach_speed", "descent_speed", "press_speed"):
            _check(f"DepthBaselineConfig.{name}", getattr(self, name), 1e-4, 0.1)
        _check("DepthBaselineConfig.press_depth", self.press_depth, 0.0, 0.03)
        _check("DepthBaselineConfig.force_limit", self.force_limit, 0.1, 100.0)
        _check("DepthBaselineConfig.backoff_margin", self.backoff_margin, 0.0, 100.0)
        _check("DepthBaselineConfig.contact_force", self.contact_force, 0.0, 50.0)
        _check("DepthBaselineConfig.servo_gain", self.servo_gain, 0.01, 1.0)


# ---------------------------------------------------------------------------- sensor
def simulate_depth_noise(depth: np.ndarray, config: DepthNoiseConfig, rng: np.random.Generator) -> np.ndarray:
    """What the sensor measures of an ideal depth image `depth` (m, (H, W)): float32 (H, W)
    with NaN where there is no measurement (out of range, at a discontinuity, dropped out).

    All randomness comes from `rng`, a fixed number of draws per image: the same generator
    state gives the same image.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    z = np.asarray(depth, dtype=np.float64)
    if z.ndim != 2 or min(z.shape) < 2:
        raise ValueError(f"depth must be an image (H, W) with H, W >= 2, got shape {z.shape}")
    valid = np.isfinite(z) & (z >= config.min_range) & (z <= config.max_range)
    edges = np.zeros(z.shape, dtype=bool)
    if config.edge_width > 0:
        with np.errstate(invalid="ignore"):
            jump_x = np.abs(np.diff(z, axis=1)) > config.edge_threshold
            jump_y = np.abs(np.diff(z, axis=0)) > config.edge_threshold
        edges[:, 1:] |= jump_x
        edges[:, :-1] |= jump_x
        edges[1:, :] |= jump_y
        edges[:-1, :] |= jump_y
        if config.edge_width > 1:
            edges = ndimage.binary_dilation(edges, iterations=config.edge_width - 1)
    noise = rng.standard_normal(z.shape)
    dropped = rng.random(z.shape) < config.dropout
    measured = np.where(valid, z + noise * config.sigma(np.where(valid, z, 0.0)), np.nan)
    measured[edges | dropped] = np.nan
    return measured.astype(np.float32)


@dataclass(frozen=True, eq=False)
class CameraCalibration:
    """Known intrinsics and extrinsics of the depth sensor."""

    K: np.ndarray
    """Intrinsic matrix (3x3): fx, fy (pixels), principal point cx, cy in pixel indices."""
    T_world_camera: np.ndarray
    """4x4 transform world <- camera, OpenCV camera frame (x right, y down, z forward), metres."""
    width: int
    """Image width (pixels)."""
    height: int
    """Image height (pixels)."""

    @classmethod
    def from_opengl(cls, view: np.ndarray, projection: np.ndarray, width: int, height: int) -> "CameraCalibration":
        """From the 4x4 OpenGL view (world -> camera, camera looking down −z) and projection
        matrices (as :meth:`World.camera_matrices` gives them) and the image size."""
        V, P = np.asarray(view, dtype=float), np.asarray(projection, dtype=float)
        if V.shape != (4, 4) or P.shape != (4, 4):
            raise ValueError(f"view and projection must be 4x4, got {V.shape} and {P.shape}")
        ou, ov = RENDER_PIXEL_OFFSET
        K = np.array([
            [P[0, 0] * width / 2, 0.0, (1.0 - P[0, 2]) * width / 2 - ou],
            [0.0, P[1, 1] * height / 2, (1.0 + P[1, 2]) * height / 2 - ov],
            [0.0, 0.0, 1.0],
        ])
        T = np.linalg.inv(V) @ np.diag([1.0, -1.0, -1.0, 1.0])  # OpenGL camera axes -> OpenCV axes
        return cls(K=K, T_world_camera=T, width=int(width), height=int(height))

    def back_project(self, depth: np.ndarray) -> np.ndarray:
        """World-frame points (H, W, 3), metres, of a depth image (m along the optical axis,
        (H, W)); NaN where the depth is missing."""
        z = np.asarray(depth, dtype=np.float64)
        if z.shape != (self.height, self.width):
            raise ValueError(f"depth must have shape {(self.height, self.width)}, got {z.shape}")
        (fx, _, cx), (_, fy, cy) = self.K[0], self.K[1]
        u, v = np.meshgrid(np.arange(self.width, dtype=np.float64), np.arange(self.height, dtype=np.float64))
        cam = np.stack([(u - cx) / fx * z, (v - cy) / fy * z, z], axis=-1)
        R, t = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3]
        return cam @ R.T + t


class DepthCamera:
    """A calibrated depth sensor at the World's scene-camera pose.

    ``capture(world)`` renders the scene (occluder included) at this sensor's resolution and
    applies the noise model with the sensor's own generator (seeded: the same seed and the
    same scenes give the same measurements).
    """

    def __init__(self, config: DepthCameraConfig | None = None, rng: np.random.Generator | None = None, seed: int = 0) -> None:
        self.config = config or DepthCameraConfig()
        if not isinstance(self.config, DepthCameraConfig):
            raise ValueError(f"config must be a DepthCameraConfig, got {type(self.config).__name__}")
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.rng = rng if rng is not None else np.random.default_rng(seed)

    def size(self, world) -> tuple[int, int]:
        """(width, height) in pixels in `world`: the configured width, the scene camera's aspect."""
        cam = world.config.camera
        w = self.config.width
        h = w * cam.height / cam.width
        if abs(h - round(h)) > 1e-9:
            raise ValueError(f"DepthCameraConfig.width={w} gives a non-integer height for the camera's {cam.width}:{cam.height} aspect")
        return w, int(round(h))

    def calibration(self, world) -> CameraCalibration:
        """The sensor's calibration in `world` (its current camera pose)."""
        view, proj = world.camera_matrices()
        return CameraCalibration.from_opengl(view, proj, *self.size(world))

    def capture(self, world) -> tuple[np.ndarray, CameraCalibration]:
        """One measurement: noisy depth (m, float32 (H, W), NaN = missing) and the calibration."""
        w, h = self.size(world)
        ideal = world.render_depth(w, h)
        return simulate_depth_noise(ideal, self.config.noise, self.rng), self.calibration(world)


# ---------------------------------------------------------------------------- controller
class DepthCameraBaseline:
    """``act(obs, info) -> action``: the conventional scene-reconstruction controller (D2F).

    Needs the env (``action_mode="position"``) for its depth sensor, which looks at the
    env's World from the scene camera's pose; the observation itself is ignored. Inputs:
    depth measurements, the known phantom model, and from `info` the robot's own probe
    position (``probe_position``, m, world frame), the F/T reading (``normal_force``, N) and
    ``in_contact`` (read from the F/T sensor), all in the sensor part of `info`; never
    ``info["privileged"]`` (the true target, the phantom's pose).

    The phantom model is `phantom` if given, else the nominal spec of the phantom the World
    placed (:meth:`~sonobot.env.scan_env.UltrasoundScanEnv.known_phantom`: the operator tells
    the system which phantom is on the table, e.g. for ``phantom="random"``; its pose is
    unknown and reconstructed).

    One instance serves many episodes: it restarts when ``info["time_s"]`` does not increase
    (an env reset) or on :meth:`reset`. Sensor noise comes from one generator seeded with
    `seed`, continued across episodes (a fresh instance replays the same sequence).

    State of the current episode: ``estimate`` (the latest trusted :class:`Reconstruction`,
    None until one succeeds), ``last_scan`` (the latest, trusted or not), ``scans`` and
    ``rejected`` (counts), ``phase`` ("scan": no trusted estimate yet, the probe holds
    still; "approach", "descend", "press") and ``touched`` (contact was detected).
    """

    def __init__(self, env, config: DepthBaselineConfig | None = None, phantom: PhantomSpec | None = None, seed: int = 0) -> None:
        self.config = config or DepthBaselineConfig()
        if not isinstance(self.config, DepthBaselineConfig):
            raise ValueError(f"config must be a DepthBaselineConfig, got {type(self.config).__name__}")
        if phantom is not None and not isinstance(phantom, PhantomSpec):
            raise ValueError(f"phantom must be a PhantomSpec or None, got {type(phantom).__name__}")
        base = getattr(env, "unwrapped", env)
        cfg = getattr(base, "cfg", None)
        if cfg is None or not hasattr(base, "action_space"):
            raise ValueError("env must be a sonobot UltrasoundScanEnv (or a wrapper of one)")
        if cfg.action_mode != "position":
            raise ValueError(f"DepthCameraBaseline drives the D2F interface: the env's action_mode must be 'position', got {cfg.action_mode!r}")
        self.env = base
        self.phantom = phantom
        self.agent_hz = float(cfg.agent_hz)
        self.max_step = np.asarray(base.action_space.high, dtype=float)
        self.camera = DepthCamera(self.config.camera, seed=seed)
        self.reset()

    def reset(self) -> None:
        """Forget the episode: the next call scans the scene anew."""
        self.estimate: Reconstruction | None = None
        self.last_scan: Reconstruction | None = None
        self.scans = 0
        self.rejected = 0
        self.phase = "scan"
        self.touched = False
        self._t_last: float | None = None
        self._t_scan = -math.inf

    # ------------------------------------------------------------------ sensing
    def scan(self, probe_position: np.ndarray | None = None) -> Reconstruction:
        """Capture a depth image of the env's World now and reconstruct the target."""
        world = self.env.world
        if world is None:
            raise RuntimeError("the env has no world yet: reset it before acting")
        depth, calib = self.camera.capture(world)
        spec = self.phantom or self.env.known_phantom()  # which phantom, not its drawn yaw or stiffness
        rec = reconstruct(calib.back_project(depth), spec, self.config.reconstruction, probe_position)
        self.scans += 1
        self.last_scan = rec
        if rec.ok:
            self.estimate = rec
        else:
            self.rejected += 1
        return rec

    # ------------------------------------------------------------------ acting
    def act(self, obs, info: dict) -> np.ndarray:
        """The probe displacement increment (m, world frame) for this agent step."""
        c = self.config
        t = float(info["time_s"])
        if self._t_last is not None and t <= self._t_last:
            self.reset()
        self._t_last = t
        probe = np.asarray(info["probe_position"], dtype=float)
        normal = float(info["normal_force"])
        self.touched |= bool(info.get("in_contact", False)) or normal > c.contact_force
        due = c.rescan_period_s is not None and t - self._t_scan >= c.rescan_period_s - 1e-9
        if self.estimate is None or (due and not self.touched):
            self.scan(probe)
            self._t_scan = t
        if self.estimate is None:
            self.phase = "scan"
            return np.zeros(3, dtype=np.float32)
        target = self.estimate.target
        dxy = target[:2] - probe[:2]
        if self.touched:
            self.phase = "press"
            goal_z, speed = target[2] - c.press_depth, c.press_speed
        elif self.phase in ("scan", "approach") and float(np.hypot(*dxy)) > c.xy_tolerance:
            self.phase = "approach"
            goal_z, speed = target[2] + c.hover_height, c.approach_speed
        else:
            self.phase = "descend"
            goal_z, speed = target[2] - c.press_depth, c.descent_speed
        step = c.servo_gain * np.array([dxy[0], dxy[1], goal_z - probe[2]])
        bound = speed / self.agent_hz
        norm = float(np.linalg.norm(step))
        if norm > bound:
            step *= bound / norm
        if normal >= c.force_limit + c.backoff_margin:
            step[2] = c.press_speed / self.agent_hz  # too hard: back off
        elif normal >= c.force_limit:
            step[2] = max(step[2], 0.0)  # force guard: press no deeper
        return np.clip(step, -self.max_step, self.max_step).astype(np.float32)


__all__ = [
    "CameraCalibration",
    "DepthBaselineConfig",
    "DepthCamera",
    "DepthCameraBaseline",
    "DepthCameraConfig",
    "DepthNoiseConfig",
    "PoseFit",
    "Reconstruction",
    "ReconstructionConfig",
    "fit_phantom_pose",
    "model_signed_distance",
    "reconstruct",
    "segment_phantom",
    "simulate_depth_noise",
    "yaw_symmetry",
]
