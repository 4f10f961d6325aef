"""The human view of an episode: camera image | US image | force trace, side by side (uint8 RGB)."""

from __future__ import annotations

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
