"""Target templates: the view the agent should reach, simulated or supplied by the user.

The paper compares the live image with a segmented pre-operative image of the target. Here the
default template is the simulator's own image at the target view (:func:`template_pose`: probe
vertical above the target centre, lateral axis along phantom x, pressed in by the indentation
of `TEMPLATE_FORCE_N`), the same tissue the agent will scan, as a reference scan of the
patient would be; a user can load their own image with :func:`load_template`.

Two templates serve the environment (:class:`sonobot.env.scan_env.UltrasoundScanEnv`):

* :func:`pressed_view` at the phantom's true yaw and stiffness: the referee's template, behind
  the reward and the success criterion (privileged: it needs the true pose);
* :func:`yaw_bank`, the views over a grid of yaws at the phantom's nominal stiffness: what a
  real system that knows which phantom lies on the table, but neither how it was turned nor
  how stiff it is today, can compare its image with (behind everything that acts at test time;
  :class:`sonobot.ultrasound.similarity.TemplateBank`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sonobot.sim.phantoms import PhantomSpec, get_phantom
from sonobot.ultrasound.config import UltrasoundConfig
from sonobot.ultrasound.similarity import TemplateBank, TemplateMatcher
from sonobot.ultrasound.simulator import UltrasoundSimulator, probe_pose_on_surface

TEMPLATE_FORCE_N = 12.0
"""Normal force (N) of every template view: the paper's imaging force (~12 N), the force the
privileged controller holds; well inside the saturated coupling range. The one place it is set."""
BANK_STEP_DEG = 5.0
"""Spacing (degrees) of the yaws of :func:`yaw_bank`: the view of a bank entry is at most
2.5° off the probe's true yaw."""


def pressed_pose(
    phantom: PhantomSpec | str,
    normal_force: float = TEMPLATE_FORCE_N,
    *,
    dx: float = 0.0,
    dy: float = 0.0,
    yaw: float = 0.0,
) -> np.ndarray:
    """Pose (4x4, phantom frame) of a vertical probe above the target centre shifted by
    (dx, dy) m, lateral axis along phantom x rotated by `yaw` rad, its face pressed into the
    surface by the static indentation normal_force / stiffness (N, N/m)."""
    spec = get_phantom(phantom)
    if not (math.isfinite(normal_force) and normal_force >= 0):
        raise ValueError(f"normal_force must be a finite force >= 0 N, got {normal_force!r}")
    c = spec.target_center
    return probe_pose_on_surface(
        spec, float(c[0] + dx), float(c[1] + dy), yaw=yaw, indent_m=normal_force / spec.stiffness_n_per_m
    )


def template_pose(
    phantom: PhantomSpec | str, normal_force: float = TEMPLATE_FORCE_N, *, yaw: float = 0.0
) -> np.ndarray:
    """Pose (4x4, phantom frame) of the template view: the target view (probe vertical above
    the target centre, lateral axis along phantom x rotated by `yaw` rad) pressed in by
    normal_force / stiffness."""
    return pressed_pose(phantom, normal_force, yaw=yaw)


def template(
    phantom: PhantomSpec | str,
    config: UltrasoundConfig | None = None,
    *,
    seed: int = 0,
    normal_force: float = TEMPLATE_FORCE_N,
    yaw: float = 0.0,
) -> np.ndarray:
    """The simulated target view (H, W) uint8 of a phantom, face fully in contact.

    `seed` is the speckle seed: use the simulator's seed to get exactly the image it gives at
    :func:`template_pose`. For the reward, pass the spec with the episode's stiffness
    (``spec.with_stiffness(k)``) and the force the controller holds (N): MI depends on how
    far the face presses in."""
    sim = UltrasoundSimulator(phantom, config, seed=seed)
    contact = np.ones(sim.config.contact_rays, dtype=bool)
    return sim.image(template_pose(sim.phantom, normal_force, yaw=yaw), contact, normal_force)


def pressed_view(sim: UltrasoundSimulator, yaw_deg: float, normal_force: float = TEMPLATE_FORCE_N, rays: int = 16,
                 spec: PhantomSpec | None = None) -> np.ndarray:
    """The image (H, W) uint8 that the env's probe gets pressing the phantom `spec` (default:
    `sim`'s; its stiffness sets the indentation) on the target with `normal_force` N, its
    lateral axis at `yaw_deg` degrees in the phantom frame (minus the phantom's yaw for the
    env's probe, whose array lies along world x): vertical above the target centre, pressed in
    by normal_force / stiffness, the face's coupling read at `rays` points across it as the env
    reads it."""
    from sonobot.sim.world import face_points

    spec = spec or sim.phantom
    c = spec.target_center
    pose = probe_pose_on_surface(spec, float(c[0]), float(c[1]), yaw=math.radians(yaw_deg), indent_m=normal_force / spec.stiffness_n_per_m)
    contact = spec.face_contact(face_points(pose[:3, 3], pose[:3, :3], rays))
    return sim.image(pose, contact, normal_force)


def bank_yaws(yaw_range_deg: float, step_deg: float = BANK_STEP_DEG) -> np.ndarray:
    """The yaws (degrees) of a bank over ±`yaw_range_deg`: evenly spaced at most `step_deg`
    apart, both ends included (one yaw, 0, for a range of 0)."""
    if not (math.isfinite(yaw_range_deg) and 0 <= yaw_range_deg <= 180 and math.isfinite(step_deg) and step_deg > 0):
        raise ValueError(f"a yaw bank needs yaw_range_deg in [0, 180] and step_deg > 0 degrees, got {yaw_range_deg!r}, {step_deg!r}")
    n = int(math.ceil(2 * yaw_range_deg / step_deg - 1e-9))
    return np.linspace(-yaw_range_deg, yaw_range_deg, n + 1)


def yaw_bank(sim: UltrasoundSimulator, spec: PhantomSpec, yaw_range_deg: float, normal_force: float = TEMPLATE_FORCE_N,
             rays: int = 16, step_deg: float = BANK_STEP_DEG) -> TemplateBank:
    """The :class:`TemplateBank` of :func:`pressed_view` at every yaw of :func:`bank_yaws`
    over ±`yaw_range_deg` (the range the phantom may be turned by, a prior a real system
    knows, not the yaw drawn), on the phantom `spec`: pass its nominal spec (the stiffness it
    is made with, not the one drawn for the episode), and no true pose enters the bank."""
    yaws = bank_yaws(yaw_range_deg, step_deg)
    return TemplateBank([TemplateMatcher(pressed_view(sim, float(y), normal_force, rays, spec)) for y in yaws], yaws)


def load_template(path: str | Path, config: UltrasoundConfig | None = None) -> np.ndarray:
    """A user-supplied template (e.g. a segmented pre-operative image) as (H, W) uint8 at the
    config's image size (bilinear resize).

    Accepted: PNG/JPEG/... (read by imageio; RGB(A) is converted to gray by luminance) or .npy
    (2-D, or 3-D with 1, 3 or 4 channels last). Float data in [0, 1] is scaled to [0, 255],
    other values are clipped to [0, 255]. Rows must be depth (row 0 at the probe face) and
    columns lateral, as in the simulated image. Raises ValueError naming the file if it cannot
    be read or has the wrong shape or non-finite values.
    """
    from scipy.ndimage import zoom

    cfg = config if config is not None else UltrasoundConfig()
    path = Path(path)
    try:
        if path.suffix.lower() == ".npy":
            data = np.load(path, allow_pickle=False)
        else:
            import imageio.v3 as iio

            data = iio.imread(path, plugin="pillow")  # PNG, JPEG, BMP, TIFF, ...
    except Exception as exc:  # any reader failure: missing file, bad format, truncated data
        raise ValueError(f"template file {str(path)!r} could not be read: {exc}") from exc
    data = np.asarray(data)
    if data.ndim == 3 and data.shape[2] in (1, 3, 4):
        data = data[..., 0] if data.shape[2] == 1 else data[..., :3].astype(np.float64) @ (0.299, 0.587, 0.114)
    if data.ndim != 2 or min(data.shape) < 4:
        raise ValueError(
            f"template file {str(path)!r} must hold a 2-D gray image (or RGB/RGBA, channels last) "
            f"of at least 4x4 pixels, got shape {np.shape(data)}"
        )
    if not np.issubdtype(data.dtype, np.number) or not np.all(np.isfinite(data)):
        raise ValueError(f"template file {str(path)!r} must hold finite numbers, got dtype {data.dtype}")
    img = data.astype(np.float64)
    if np.issubdtype(data.dtype, np.floating) and img.max() <= 1.0:
        img *= 255.0
    rows, cols = cfg.image_shape
    if img.shape != (rows, cols):
        img = zoom(img, (rows / img.shape[0], cols / img.shape[1]), order=1, grid_mode=True, mode="nearest")
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
