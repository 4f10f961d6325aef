"""Segmentation of a phantom in a world-frame point cloud and the fit of its known model.

The reconstruction half of the scene-reconstruction baseline
(:mod:`sonobot.baselines.depth_camera`), a function of the points alone: no sensor, no
world. :func:`segment_phantom` finds the phantom's points in an organized cloud,
:func:`fit_phantom_pose` fits the model's pose (x, y, yaw) to them, and :func:`reconstruct`
does both, locates the surface point above the target and judges how far to trust it.

Frames: world (origin at the robot base on the table top, z up, metres); the phantom frame
(:class:`~sonobot.sim.phantoms.PhantomSpec`: origin at the centre of its footprint on the
table, z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.optimize import least_squares

from sonobot.sim.phantoms import MESH_SHAPES, PhantomSpec, yaw_symmetry


def _check(name: str, value, lo: float, hi: float, integer: bool = False) -> float:
    ok_type = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float, np.integer, np.floating))
    if isinstance(value, bool) or not ok_type or not math.isfinite(value) or not (lo <= value <= hi):
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name} must be {kind} in [{lo}, {hi}], got {value!r}")
    return value


# ---------------------------------------------------------------------------- config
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


# ---------------------------------------------------------------------------- segmentation and fit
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
    if spec.shape in MESH_SHAPES:
        raise ValueError(f"the scene-reconstruction baseline fits box, tiered and dome models, not the {spec.shape!r} of phantom {spec.name!r}")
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


__all__ = [
    "PoseFit",
    "Reconstruction",
    "ReconstructionConfig",
    "fit_phantom_pose",
    "model_signed_distance",
    "reconstruct",
    "segment_phantom",
]
