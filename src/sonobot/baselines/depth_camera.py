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
from scipy.optimize import least_squares

from sonobot.sim.phantoms import PhantomSpec, yaw_symmetry

RENDER_PIXEL_OFFSET = (0.0, 1.0)
"""Where PyBullet's TinyRenderer samples pixel (col, row): at (col + 0.0, row + 1.0) pixels
from the image's top-left corner (it rasterizes at integer coordinates with rows flipped),
not at the pixel centre (col + 0.5, row + 0.5). Measured against ray casts through the
pixels (phantom scene, 64-160 px, offsets searched in 0.1 px steps): 89% of the pixels
agree within 0.1 mm (the rest are silhouette pixels); at the pixel centres the phantom's
walls come out shifted by ~1 mm. The sensor's "calibration" of the renderer."""


def _check(name: str, value, lo: float, hi: float, integer: bool = False) -> float:
    ok_type = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float, np.integer, np.floating))
    if isinstance(value, bool) or not ok_type or not math.isfinite(value) or not (lo <= value <= hi):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name} must be {kind} in [{lo}, {hi}], got {value!r}")
    return value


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
class ReconstructionConfig:
    """Segmentation of the phantom in the cloud and the fit of its known model."""

    min_height: float = 0.005
    """Points at most this high (m) above the table top (z = 0) are the table and dropped."""
    height_margin: float = 0.015
    """Points higher than the model's top plus this (m) are dropped (robot, occluder)."""
    region_low: tuple[float, float] = (0.10, -0.30)
    """Lower corner (x, y) of the work area (m, world frame); points outside it are dropped."""
    region_high: tuple[float, float] = (0.65, 0.30)
    """Upper corner (x, y) of the work area (m, world frame)."""
    probe_mask_radius: float = 0.035
    """Radius (m) of the vertical cylinder around the probe's known position whose points are
    the robot itself and dropped (the probe body is 4 cm wide)."""
    probe_mask_below: float = 0.004
    """The probe mask starts this far (m) below the probe face (noise, edge pixels)."""
    min_points: int = 100
    """Fewest phantom points (after segmentation) for a reconstruction to be trusted."""
    max_fit_points: int = 2500
    """At most this many points (evenly strided) enter the least-squares fit (speed)."""
    loss_scale: float = 0.002
    """Scale (m) of the robust soft-L1 loss: residuals beyond it count linearly, not squared."""
    inlier_distance: float = 0.004
    """A point within this distance (m) of the fitted model's surface is an inlier."""
    min_inlier_fraction: float = 0.8
    """Fewest inliers (fraction of the points) for a reconstruction to be trusted."""
    max_target_std: float = 0.002
    """Largest standard deviation (m) of the target's horizontal position, propagated from
    the fit's Gauss-Newton covariance, for a reconstruction to be trusted: a view that only
    shows part of the top (an occluder) leaves the pose unconstrained and is rejected."""
    top_band: float = 0.006
    """Points within this (m) of the model's highest point form the top layer that starts
    the fit (its centroid and principal axis)."""
    yaw_prior: float = 0.0
    """Yaw (rad) the phantom is known to be placed near. A box or tiered model looks the same
    turned by π (a square one by π/2) and a dome at any yaw: the fit returns the solution
    nearest this yaw (the operator places the phantom roughly aligned with the robot's x)."""
    max_yaw_offset: float = math.radians(45.0)
    """Largest |yaw − yaw_prior| (rad) of a trusted fit: the placement is known to this
    precision (the env places phantoms within ±20°). A partial view can fit the model turned
    by 90° as well as the right one; such a fit is rejected."""

    def __post_init__(self) -> None:
        _check("ReconstructionConfig.min_height", self.min_height, 0.0, 0.1)
        _check("ReconstructionConfig.height_margin", self.height_margin, 0.0, 0.5)
        lo, hi = tuple(self.region_low), tuple(self.region_high)
        if len(lo) != 2 or len(hi) != 2 or not all(math.isfinite(v) for v in lo + hi) or not (lo[0] < hi[0] and lo[1] < hi[1]):
            raise ValueError(f"ReconstructionConfig.region_low/high must be (x, y) corners with low < high, got {self.region_low!r}, {self.region_high!r}")
        _check("ReconstructionConfig.probe_mask_radius", self.probe_mask_radius, 0.0, 0.5)
        _check("ReconstructionConfig.probe_mask_below", self.probe_mask_below, 0.0, 0.1)
        _check("ReconstructionConfig.min_points", self.min_points, 3, 10**6, integer=True)
        _check("ReconstructionConfig.max_fit_points", self.max_fit_points, 10, 10**6, integer=True)
        _check("ReconstructionConfig.loss_scale", self.loss_scale, 1e-5, 0.1)
        _check("ReconstructionConfig.inlier_distance", self.inlier_distance, 1e-5, 0.1)
        _check("ReconstructionConfig.min_inlier_fraction", self.min_inlier_fraction, 0.0, 1.0)
        _check("ReconstructionConfig.max_target_std", self.max_target_std, 1e-5, 1.0)
        _check("ReconstructionConfig.top_band", self.top_band, 1e-4, 0.1)
        _check("ReconstructionConfig.yaw_prior", self.yaw_prior, -math.pi, math.pi)
        _check("ReconstructionConfig.max_yaw_offset", self.max_yaw_offset, 0.0, math.pi)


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


# ---------------------------------------------------------------------------- reconstruction
def segment_phantom(points: np.ndarray, spec: PhantomSpec, config: ReconstructionConfig,
                    probe_position: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask (H, W) of the phantom's pixels in a world-frame cloud (H, W, 3).

    Drops missing points, the table (height band), points outside the work area or above
    the model's top, and the robot's probe (around `probe_position`, m, world frame, if
    given); keeps the largest connected region of the image and the regions whose centroid
    lies within the model's footprint radius of it (fragments an occluder cut off).
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 3 or pts.shape[2] != 3:
        raise ValueError(f"points must be an organized cloud (H, W, 3), got shape {pts.shape}")
    x, y, z = pts[..., 0], pts[..., 1], pts[..., 2]
    with np.errstate(invalid="ignore"):
        keep = np.isfinite(z) & (z > config.min_height) & (z < spec.size[2] + config.height_margin)
        keep &= (x >= config.region_low[0]) & (x <= config.region_high[0]) & (y >= config.region_low[1]) & (y <= config.region_high[1])
        if probe_position is not None:
            pp = np.asarray(probe_position, dtype=float)
            near = (x - pp[0]) ** 2 + (y - pp[1]) ** 2 < config.probe_mask_radius**2
            keep &= ~(near & (z > pp[2] - config.probe_mask_below))
    labels, n = ndimage.label(keep, structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        return keep
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    sizes[0] = 0
    idx = np.arange(1, n + 1)
    cx = ndimage.mean(x, labels, idx)
    cy = ndimage.mean(y, labels, idx)
    big = int(np.argmax(sizes[1:]))
    near_big = np.hypot(cx - cx[big], cy - cy[big]) <= spec.footprint_radius
    return np.isin(labels, idx[near_big])


def model_signed_distance(spec: PhantomSpec, local: np.ndarray) -> np.ndarray:
    """Signed distance (m, (N,)) of points (N, 3), phantom frame, to the model's solid:
    negative inside. Boxes (box, tiered): the union of the boxes; dome: the sphere cut by
    the table plane. Exact outside the solid, a lower bound of the depth inside."""
    q = np.asarray(local, dtype=np.float64)
    boxes = spec.boxes()
    if boxes is None:
        r = spec.curvature_radius
        c = np.array([0.0, 0.0, spec.size[2] - r])
        return np.maximum(np.linalg.norm(q - c, axis=1) - r, -q[:, 2])
    best = np.full(len(q), np.inf)
    for b in boxes:
        d = np.abs(q - np.asarray(b[:3])) - np.asarray(b[3:])
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
        inside = np.minimum(d.max(axis=1), 0.0)
        best = np.minimum(best, outside + inside)
    return best


def _wrap_near(yaw: float, prior: float, order: int) -> float:
    """The yaw equivalent to `yaw` under an `order`-fold symmetry nearest `prior`."""
    period = 2 * math.pi / order
    return prior + (yaw - prior + period / 2) % period - period / 2


def _residuals(params: np.ndarray, pts: np.ndarray, spec: PhantomSpec, yaw_fixed: float | None) -> np.ndarray:
    """Signed distances of `pts` (world) to the model at params = (x, y, yaw), or, with
    `yaw_fixed` (the dome), params = (x, y, radial surface offset in m)."""
    x, y = params[0], params[1]
    if yaw_fixed is not None:
        r = spec.curvature_radius
        centre = np.array([x, y, spec.size[2] - r])
        return np.maximum(np.linalg.norm(pts - centre, axis=1) - (r + params[2]), -pts[:, 2])
    c, s = math.cos(params[2]), math.sin(params[2])
    dx, dy = pts[:, 0] - x, pts[:, 1] - y
    local = np.stack([c * dx + s * dy, -s * dx + c * dy, pts[:, 2]], axis=1)  # world -> phantom frame
    return model_signed_distance(spec, local)


@dataclass(frozen=True, eq=False)
class PoseFit:
    """The fitted pose of a phantom model and its uncertainty."""

    pose: np.ndarray
    """Pose (x, y, yaw): m, m, rad, world frame (the phantom stands on the table)."""
    covariance: np.ndarray
    """Gauss-Newton covariance (3x3) of (x, y, yaw) in m², m·rad, rad²; inf where the points
    do not constrain the pose; the dome's yaw rows are 0 (fixed by the prior, not fitted)."""
    residuals: np.ndarray
    """Signed distances (m, (N,)) of all the points to the fitted model."""


def _covariance(sol, n_params: int) -> np.ndarray:
    """Gauss-Newton covariance of a robust least-squares solution (scipy's modified Jacobian)."""
    J = np.asarray(sol.jac, dtype=np.float64)
    dof = max(J.shape[0] - n_params, 1)
    try:
        return np.linalg.inv(J.T @ J) * (2.0 * sol.cost / dof)
    except np.linalg.LinAlgError:
        return np.full((n_params, n_params), np.inf)


def fit_phantom_pose(points: np.ndarray, spec: PhantomSpec, config: ReconstructionConfig) -> PoseFit:
    """Pose (x, y, yaw) of the model `spec` that best explains `points` (N, 3), m, world frame.

    Robust (soft-L1) least squares of the model's signed distance, from the centroid and
    principal axis of the top layer; for a symmetric model also from the axis turned by
    90°, keeping the lower cost. The yaw is returned nearest ``config.yaw_prior``; a dome's
    yaw is not observable and is set to the prior. A dome's fit also estimates a radial
    offset of its surface (a nuisance parameter, not returned): the curvature is the least
    certain part of such a model, and PyBullet renders the sphere as a polygon mesh lying
    ~3.3 mm inside the collision sphere, which would otherwise pull the centre 3-5 mm
    towards the camera (measured; with the offset < 0.5 mm). The residuals are those of
    the fitted model, offset included.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 3 or not np.all(np.isfinite(pts)):
        raise ValueError(f"points must be finite (N, 3) with N >= 3, got shape {pts.shape}")
    full = pts
    if len(pts) > config.max_fit_points:
        pts = pts[:: int(math.ceil(len(pts) / config.max_fit_points))]
    top = pts[pts[:, 2] > pts[:, 2].max() - config.top_band]
    if len(top) < 3:
        top = pts
    x0, y0 = top[:, 0].mean(), top[:, 1].mean()
    order = yaw_symmetry(spec)
    prior = config.yaw_prior
    robust = {"loss": "soft_l1", "f_scale": config.loss_scale}
    if order == 0:
        sol = least_squares(_residuals, [x0, y0, 0.0], args=(pts, spec, prior), x_scale=[0.01, 0.01, 0.01], **robust)
        cov = np.zeros((3, 3))
        cov[:2, :2] = _covariance(sol, 3)[:2, :2]
        return PoseFit(np.array([sol.x[0], sol.x[1], prior]), cov, _residuals(sol.x, full, spec, prior))
    spread = np.cov((top[:, :2] - [x0, y0]).T)
    evals, evecs = np.linalg.eigh(spread)
    axis = evecs[:, int(np.argmax(evals))]
    yaw_pca = math.atan2(axis[1], axis[0])
    if spec.size[1] > spec.size[0]:  # the long side is the model's y
        yaw_pca -= math.pi / 2
    best = None
    for yaw0 in (yaw_pca, yaw_pca + math.pi / 2):
        sol = least_squares(_residuals, [x0, y0, _wrap_near(yaw0, prior, order)], args=(pts, spec, None),
                            x_scale=[0.01, 0.01, 0.1], **robust)
        if best is None or sol.cost < best.cost:
            best = sol
    pose = np.array([best.x[0], best.x[1], _wrap_near(float(best.x[2]), prior, order)])
    return PoseFit(pose, _covariance(best, 3), _residuals(pose, full, spec, None))


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """The result of one scan: the fitted phantom pose, the target, and how far to trust them."""

    ok: bool
    """Whether the reconstruction passed the quality checks (points, inliers, plausible yaw,
    target uncertainty)."""
    reason: str | None
    """Why it was rejected (None when ok)."""
    pose: np.ndarray | None
    """Fitted phantom pose (x, y, yaw): m, m, rad, world frame; None if no fit was possible."""
    target: np.ndarray | None
    """The surface point above the target (m, world frame) from the fitted model; None without a fit."""
    n_points: int
    """Phantom points after segmentation."""
    inlier_fraction: float
    """Fraction of the points within ``inlier_distance`` of the fitted model (0 without a fit)."""
    rms: float
    """Root-mean-square distance (m) of the points to the fitted model (nan without a fit)."""
    target_std: float
    """Largest standard deviation (m) of the target's horizontal position propagated from the
    pose covariance (inf when the points do not constrain the pose, nan without a fit)."""
    points: np.ndarray
    """The segmented phantom points (n_points, 3), m, world frame."""


def reconstruct(points: np.ndarray, spec: PhantomSpec, config: ReconstructionConfig | None = None,
                probe_position: np.ndarray | None = None) -> Reconstruction:
    """Segment the phantom in a world-frame cloud (H, W, 3), fit the known model `spec`, and
    locate the surface point above its target. Never raises on a bad scene: a scan that
    cannot be trusted comes back with ``ok=False`` and a reason."""
    cfg = config or ReconstructionConfig()
    if not isinstance(spec, PhantomSpec):
        raise ValueError(f"spec must be a PhantomSpec, got {type(spec).__name__}")
    if not isinstance(cfg, ReconstructionConfig):
        raise ValueError(f"config must be a ReconstructionConfig, got {type(cfg).__name__}")
    mask = segment_phantom(points, spec, cfg, probe_position)
    pts = np.asarray(points, dtype=np.float64)[mask]
    n = len(pts)
    if n < cfg.min_points:
        return Reconstruction(False, f"too few phantom points ({n} < {cfg.min_points})", None, None, n, 0.0,
                              float("nan"), float("nan"), pts)
    fit = fit_phantom_pose(pts, spec, cfg)
    x, y, yaw = fit.pose
    c, s = math.cos(yaw), math.sin(yaw)
    tp = spec.target_surface_point
    target = np.array([x + c * tp[0] - s * tp[1], y + s * tp[0] + c * tp[1], tp[2]])
    # d target_xy / d (x, y, yaw)
    J = np.array([[1.0, 0.0, -s * tp[0] - c * tp[1]], [0.0, 1.0, c * tp[0] - s * tp[1]]])
    cov = fit.covariance
    if np.all(np.isfinite(cov)):
        target_std = float(np.sqrt(max(np.linalg.eigvalsh(J @ cov @ J.T).max(), 0.0)))
    else:
        target_std = math.inf
    inliers = float(np.mean(np.abs(fit.residuals) <= cfg.inlier_distance))
    rms = float(np.sqrt(np.mean(fit.residuals**2)))
    reason = None
    if inliers < cfg.min_inlier_fraction:
        reason = f"model fits poorly ({inliers:.0%} inliers < {cfg.min_inlier_fraction:.0%})"
    elif abs(yaw - cfg.yaw_prior) > cfg.max_yaw_offset:
        reason = f"implausible yaw ({math.degrees(yaw):.1f}° is more than {math.degrees(cfg.max_yaw_offset):.0f}° from the prior)"
    elif not target_std <= cfg.max_target_std:
        reason = f"the points do not pin the pose down (target std {target_std * 1000:.3g} mm > {cfg.max_target_std * 1000:.3g} mm)"
    return Reconstruction(reason is None, reason, fit.pose, target, n, inliers, rms, target_std, pts)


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
