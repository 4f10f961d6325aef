"""Target templates: the view the agent should reach, simulated or supplied by the user.

The paper compares the live image with a segmented pre-operative image of the target. Here the
default template is the simulator's own image at the target view (:func:`template_pose`: probe
vertical above the target centre, lateral axis along phantom x, pressed in by the indentation
of `TEMPLATE_FORCE_N`), the same tissue the agent will scan, as a reference scan of the
patient would be; a user can load their own image with :func:`load_template`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sonobot.sim.phantoms import PhantomSpec, get_phantom
from sonobot.ultrasound.config import UltrasoundConfig
from sonobot.ultrasound.simulator import UltrasoundSimulator, probe_pose_on_surface

TEMPLATE_FORCE_N = 8.0
"""Normal force (N) of the template view: well inside the saturated coupling range."""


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
