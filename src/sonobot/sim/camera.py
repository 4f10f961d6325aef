"""The scene camera: an uncalibrated RGB(-D) pinhole camera looking at the table.

:class:`Camera` draws through the PyBullet client of the :class:`sonobot.sim.world.World`
that made it (the world owns the one client, the camera only holds its handle). Its pose
(eye, target, up: world frame, metres) is drawn at every :meth:`Camera.reset`, with the
configured jitter; images are rendered with PyBullet's tiny renderer on the CPU (no shadows), or
with ``CameraConfig.renderer="egl"`` by the OpenGL renderer of PyBullet's EGL plugin, which the
world loads (:func:`egl_plugin_path`): a GPU's where its driver offers EGL, else Mesa's software
OpenGL. The two renderers rasterise differently, so their images differ pixel by pixel: a model
trained on one renderer's images meets new ones on the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from sonobot.control._validate import float_tuple, in_range

RENDERERS = {"tiny": p.ER_TINY_RENDERER, "egl": p.ER_BULLET_HARDWARE_OPENGL}
"""CameraConfig.renderer's choices and the getCameraImage renderer each one draws with."""


def egl_plugin_path() -> str:
    """The file of PyBullet's EGL renderer plugin; ValueError where this pybullet build has none."""
    import pkgutil

    loader = pkgutil.get_loader("eglRenderer")
    if loader is None:
        raise ValueError("renderer 'egl' needs PyBullet's eglRenderer plugin, which this pybullet installation lacks; "
                         "use renderer 'tiny' (the CPU renderer, the default)")
    return loader.get_filename()


@dataclass(frozen=True)
class CameraConfig:
    """The uncalibrated RGB(-D) scene camera (no calibration is used by the learning pipeline)."""

    width: int = 128
    """Image width in pixels (> 0). 128 by measured speed; the paper used 256."""
    height: int = 128
    """Image height in pixels (> 0)."""
    eye: tuple[float, float, float] = (0.60, -0.30, 0.40)
    """Camera position (m, world frame)."""
    target: tuple[float, float, float] = (0.32, 0.0, 0.07)
    """Point the camera looks at (m, world frame)."""
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    """Up vector (world frame)."""
    fov_deg: float = 45.0
    """Vertical field of view (degrees)."""
    near: float = 0.05
    """Near clipping plane (m)."""
    far: float = 3.0
    """Far clipping plane (m)."""
    jitter_position: float = 0.0
    """Std (m) of a random offset of `eye` drawn at every reset (0 = fixed camera)."""
    jitter_target: float = 0.0
    """Std (m) of a random offset of `target` drawn at every reset."""
    renderer: str = "tiny"
    """"tiny": PyBullet's TinyRenderer on the CPU (the default, the images every shipped model was
    trained on); "egl": the OpenGL renderer of PyBullet's EGL plugin (a GPU where its driver offers
    EGL, else Mesa's software OpenGL), whose images differ from TinyRenderer's. TinyRenderer's light
    keywords (domain randomisation's lighting) do not reach the OpenGL renderer."""

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or not (0 < v <= 1024):
                raise ValueError(f"CameraConfig.{name} must be an integer in [1, 1024] pixels, got {v!r}")
        in_range(self.fov_deg, "CameraConfig.fov_deg", 5.0, 150.0)
        in_range(self.near, "CameraConfig.near", 1e-4, 10.0)
        in_range(self.far, "CameraConfig.far", self.near + 1e-3, 100.0)
        in_range(self.jitter_position, "CameraConfig.jitter_position", 0.0, 0.5)
        in_range(self.jitter_target, "CameraConfig.jitter_target", 0.0, 0.5)
        object.__setattr__(self, "eye", float_tuple(self.eye, "CameraConfig.eye (x, y, z m)", 3))
        object.__setattr__(self, "target", float_tuple(self.target, "CameraConfig.target (x, y, z m)", 3))
        if np.allclose(self.eye, self.target):
            raise ValueError("CameraConfig.eye and CameraConfig.target must differ")
        if self.renderer not in RENDERERS:
            raise ValueError(f"CameraConfig.renderer must be one of {tuple(RENDERERS)}, got {self.renderer!r}")


class Camera:
    """The scene camera of one world: view and projection per reset, RGB and metric depth.

    `client` is the world's BulletClient (not owned: the world disconnects it). The
    matrices exist after the first :meth:`reset`.
    """

    def __init__(self, client: bullet_client.BulletClient, config: CameraConfig) -> None:
        self.client = client
        self.config = config
        self._renderer = RENDERERS[config.renderer]  # getCameraImage's renderer constant
        self._view = self._proj = None
        self.eye, self.target = np.asarray(config.eye), np.asarray(config.target)
        self.light: dict = {}
        """TinyRenderer's light keywords of getCameraImage this episode (empty: its defaults)."""

    def reset(self, rng: np.random.Generator) -> None:
        """Place the camera for a new episode: eye and target (m, world frame) offset by the
        configured jitter, drawn from `rng` (no draw where a jitter is 0)."""
        cam, c = self.config, self.client
        eye = np.asarray(cam.eye) + rng.normal(0, cam.jitter_position, 3) if cam.jitter_position else np.asarray(cam.eye)
        tgt = np.asarray(cam.target) + rng.normal(0, cam.jitter_target, 3) if cam.jitter_target else np.asarray(cam.target)
        self._view = c.computeViewMatrix(eye.tolist(), tgt.tolist(), list(cam.up))
        self._proj = c.computeProjectionMatrixFOV(cam.fov_deg, cam.width / cam.height, cam.near, cam.far)
        self.eye, self.target, self.light = eye, tgt, {}

    def place(self, eye, target, up, fov_deg: float, light: dict | None = None) -> None:
        """Put the camera at `eye` looking at `target` with `up` (m and a vector, world frame) and a
        vertical field of view of `fov_deg` degrees, lit by `light` (getCameraImage's light keywords;
        None: TinyRenderer's defaults), until the next :meth:`reset` (domain randomisation)."""
        cam, c = self.config, self.client
        in_range(fov_deg, "camera field of view (degrees)", 5.0, 150.0)
        self.eye, self.target = np.asarray(eye, dtype=float), np.asarray(target, dtype=float)
        self._view = c.computeViewMatrix(self.eye.tolist(), self.target.tolist(), list(up))
        self._proj = c.computeProjectionMatrixFOV(fov_deg, cam.width / cam.height, cam.near, cam.far)
        self.light = dict(light or {})

    def render(self, depth: bool = False):
        """Camera image: RGB uint8 (H, W, 3); with `depth`, also metric depth (m) float32 (H, W)."""
        cam = self.config
        flags = p.ER_NO_SEGMENTATION_MASK
        w, h, rgba, dbuf, _ = self.client.getCameraImage(cam.width, cam.height, self._view, self._proj,
                                                          renderer=self._renderer, flags=flags, shadow=0, **self.light)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        if not depth:
            return rgb
        return rgb, self._metric_depth(dbuf, w, h)

    def _metric_depth(self, dbuf, w: int, h: int) -> np.ndarray:
        """OpenGL depth buffer values (0..1) -> metric depth (m) float32 (h, w)."""
        cam = self.config
        d = np.asarray(dbuf, dtype=np.float64).reshape(h, w)
        return (cam.far * cam.near / (cam.far - (cam.far - cam.near) * d)).astype(np.float32)

    def render_depth(self, width: int | None = None, height: int | None = None) -> np.ndarray:
        """Metric depth (m, along the optical axis) float32 (H, W) seen from the camera's
        pose and projection, optionally at another resolution of the same aspect ratio (a
        depth sensor sharing the camera's view; default: the camera's own resolution)."""
        cam = self.config
        w, h = int(width or cam.width), int(height or cam.height)
        if not (0 < w <= 2048 and 0 < h <= 2048) or w * cam.height != h * cam.width:
            raise ValueError(f"render_depth size must be within 1..2048 pixels with the camera's aspect ratio "
                             f"{cam.width}:{cam.height}, got {w}x{h}")
        _, _, _, dbuf, _ = self.client.getCameraImage(w, h, self._view, self._proj, renderer=self._renderer,
                                                      flags=p.ER_NO_SEGMENTATION_MASK, shadow=0)
        return self._metric_depth(dbuf, w, h)

    def camera_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(view, projection) 4x4 OpenGL matrices (column-major as PyBullet returns them, reshaped);
        the view maps world-frame points (m) to the camera frame (x right, y up, looking down −z)."""
        return np.asarray(self._view).reshape(4, 4).T, np.asarray(self._proj).reshape(4, 4).T

    def state(self) -> tuple:
        """The camera's pose of this episode (PyBullet's view and projection lists, eye, target) and light, for a snapshot."""
        return self._view, self._proj, self.eye, self.target, dict(self.light)

    def set_state(self, state: tuple) -> None:
        """Return to a pose from :meth:`state`."""
        self._view, self._proj, self.eye, self.target, light = state
        self.light = dict(light)
