"""The human view of an episode: camera image | US image | force trace, side by side (uint8 RGB),
and a third-person view of arm, probe and phantom (:func:`scene_view`, display only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sonobot.env.task import SuccessConfig

FORCE_AXIS_MAX = 25.0
"""Top of the force panel's axis (N)."""


def _resize_nearest(img: np.ndarray, h: int, w: int) -> np.ndarray:
    rows = (np.arange(h) * img.shape[0] // h).clip(0, img.shape[0] - 1)
    cols = (np.arange(w) * img.shape[1] // w).clip(0, img.shape[1] - 1)
    return img[rows][:, cols]


def force_panel(trace: list[float] | np.ndarray, size: int, band: SuccessConfig, limit: float = 20.0, window: int = 200) -> np.ndarray:
    """A (size, size, 3) plot of the last `window` normal-force values (N): green safe band,
    red hard limit, white trace."""
    panel = np.full((size, size, 3), 24, dtype=np.uint8)

    def row(f: float) -> int:
        return int(np.clip(size - 1 - f / FORCE_AXIS_MAX * (size - 1), 0, size - 1))

    panel[row(band.max_force) : row(band.min_force) + 1, :, 1] = 60
    panel[row(limit), :] = (200, 40, 40)
    values = np.asarray(trace, dtype=float)[-window:]
    if values.size:
        xs = np.linspace(0, size - 1, max(values.size, 2))[: values.size].astype(int)
        ys = np.array([row(v) for v in values])
        for i in range(values.size):  # vertical segments join consecutive samples
            lo, hi = (ys[i], ys[i - 1]) if i else (ys[i], ys[i])
            panel[min(lo, hi) : max(lo, hi) + 1, xs[i]] = 255
    return panel


def compose_frame(camera: np.ndarray, us_image: np.ndarray, force_trace, band: SuccessConfig) -> np.ndarray:
    """Camera view, US image (gray) and force trace as one (H, 3H, 3) uint8 frame."""
    h = camera.shape[0]
    us = _resize_nearest(us_image, h, h)
    us_rgb = np.repeat(us[:, :, None], 3, axis=2)
    return np.concatenate([camera, us_rgb, force_panel(force_trace, h, band)], axis=1)


@dataclass(frozen=True)
class SceneViewConfig:
    """A third-person camera on arm, probe and phantom, for display only: its images are never
    fed to a policy (the policy's camera is :class:`sonobot.sim.world.CameraConfig`)."""

    width: int = 480
    """Image width in pixels, in [320, 2048]."""
    height: int = 360
    """Image height in pixels, in [240, 2048]."""
    eye: tuple[float, float, float] = (0.34, -0.78, 0.34)
    """Camera position (m, world frame): beside the table, level with the probe, so that the
    press into the phantom is seen from the side."""
    target: tuple[float, float, float] = (0.24, 0.0, 0.16)
    """Point the camera looks at (m, world frame): between the arm's base and the phantom."""
    fov_deg: float = 50.0
    """Vertical field of view (degrees), in (10, 120)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.width, int) and 320 <= self.width <= 2048 and isinstance(self.height, int) and 240 <= self.height <= 2048):
            raise ValueError(f"SceneViewConfig size must be whole pixels, width in [320, 2048] and height in [240, 2048], "
                             f"got {self.width!r} x {self.height!r}")
        if not 10 < self.fov_deg < 120:
            raise ValueError(f"SceneViewConfig.fov_deg must be in (10, 120) degrees, got {self.fov_deg!r}")


def scene_view(world, view: SceneViewConfig = SceneViewConfig()) -> np.ndarray:
    """The third-person view of `world` (a :class:`sonobot.sim.world.World`, rendered with its
    own client) as uint8 RGB (height, width, 3): display only.

    It renders with the policy camera's settings (TinyRenderer, no shadow, the default light):
    PyBullet keeps a light direction or shadow passed to one getCameraImage for the client's
    later images, so a view lit otherwise would change what the policy sees next (measured:
    the shipped policy then failed an episode it images at 5.9 s)."""
    import pybullet as p

    c = world.client
    matrix = c.computeViewMatrix(list(view.eye), list(view.target), [0.0, 0.0, 1.0])
    proj = c.computeProjectionMatrixFOV(view.fov_deg, view.width / view.height, 0.05, 5.0)
    _, _, rgba, _, _ = c.getCameraImage(view.width, view.height, matrix, proj, renderer=p.ER_TINY_RENDERER,
                                        flags=p.ER_NO_SEGMENTATION_MASK, shadow=0)
    return np.asarray(rgba, dtype=np.uint8).reshape(view.height, view.width, 4)[:, :, :3].copy()
