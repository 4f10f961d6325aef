"""Drawing helpers for video frames (Pillow): fonts, labelled panels and a plot with axes.

Frames are drawn with Pillow rather than matplotlib: a frame costs about a millisecond, so a
video of every agent step adds little to an episode. Text uses matplotlib's bundled DejaVu
Sans (on disk with matplotlib; nothing is downloaded), else Pillow's own font.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

BACKGROUND = (22, 24, 30)
"""Frame background (RGB)."""
PANEL = (34, 37, 46)
"""Panel and plot background (RGB)."""
TEXT = (235, 235, 235)
"""Main text colour (RGB)."""
MUTED = (160, 165, 175)
"""Secondary text, ticks and grid (RGB)."""


@lru_cache(maxsize=16)
def font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """A sans-serif font of `size` pixels: matplotlib's DejaVu Sans, else Pillow's default."""
    import matplotlib

    path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    try:
        return ImageFont.truetype(str(path), size)
    except OSError:  # pragma: no cover - matplotlib always bundles it
        return ImageFont.load_default(size)


def paste(canvas: Image.Image, image: np.ndarray, xy: tuple[int, int], scale: int = 1) -> tuple[int, int, int, int]:
    """Paste a uint8 RGB or gray array at `xy` (top left), each pixel shown `scale` x `scale`
    (nearest neighbour: no pixel is invented); returns its box (x0, y0, x1, y1)."""
    if scale < 1:
        raise ValueError(f"scale must be a whole number >= 1, got {scale!r}")
    img = np.asarray(image, dtype=np.uint8)
    if scale > 1:
        img = img.repeat(scale, axis=0).repeat(scale, axis=1)
    if img.ndim == 2:
        img = np.repeat(img[:, :, None], 3, axis=2)
    canvas.paste(Image.fromarray(np.ascontiguousarray(img[:, :, :3])), xy)
    return xy[0], xy[1], xy[0] + img.shape[1], xy[1] + img.shape[0]


def title(draw: ImageDraw.ImageDraw, box: tuple[int, int, int, int], text: str, size: int = 15) -> None:
    """A panel title just above `box` (x0, y0, x1, y1), left aligned."""
    draw.text((box[0], box[1] - 4), text, font=font(size), fill=TEXT, anchor="ld")


def nice_step(span: float, ticks: int = 6) -> float:
    """A round tick spacing (1, 2 or 5 times a power of ten) giving about `ticks` ticks over `span`."""
    raw = max(span, 1e-9) / max(ticks, 1)
    power = 10 ** np.floor(np.log10(raw))
    return float(min((m * power for m in (1, 2, 5, 10)), key=lambda s: abs(s - raw)))


@dataclass
class Axes:
    """A plot in the pixel box (x0, y0, x1, y1) of a frame with data ranges `x` and `y`."""

    box: tuple[int, int, int, int]
    """Plot area in pixels (x0, y0, x1, y1); labels and ticks lie outside it."""
    x: tuple[float, float]
    """Data range (lo, hi) along x."""
    y: tuple[float, float]
    """Data range (lo, hi) along y."""

    def __post_init__(self) -> None:
        x0, y0, x1, y1 = self.box
        if x1 <= x0 or y1 <= y0 or self.x[1] <= self.x[0] or self.y[1] <= self.y[0]:
            raise ValueError(f"Axes needs a box and ranges of positive size, got box {self.box}, x {self.x}, y {self.y}")

    def px(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates of data points (clipped to the plot area)."""
        x0, y0, x1, y1 = self.box
        u = x0 + (np.asarray(x, float) - self.x[0]) / (self.x[1] - self.x[0]) * (x1 - x0)
        v = y1 - (np.asarray(y, float) - self.y[0]) / (self.y[1] - self.y[0]) * (y1 - y0)
        return np.clip(u, x0, x1), np.clip(v, y0, y1)

    def frame(self, draw: ImageDraw.ImageDraw, xlabel: str, ylabel: str, size: int = 13) -> None:
        """Background, grid, ticks with numbers and the axis labels."""
        x0, y0, x1, y1 = self.box
        draw.rectangle(self.box, fill=PANEL)
        f = font(size)
        for axis, (lo, hi) in (("x", self.x), ("y", self.y)):
            step = nice_step(hi - lo)
            for value in np.arange(np.ceil(lo / step) * step, hi + step * 1e-6, step):
                label = f"{value:g}"
                if axis == "x":
                    u = float(self.px(value, self.y[0])[0])
                    draw.line([(u, y0), (u, y1)], fill=(50, 54, 66))
                    draw.text((u, y1 + 4), label, font=f, fill=MUTED, anchor="mt")
                else:
                    v = float(self.px(self.x[0], value)[1])
                    draw.line([(x0, v), (x1, v)], fill=(50, 54, 66))
                    draw.text((x0 - 6, v), label, font=f, fill=MUTED, anchor="rm")
        draw.rectangle(self.box, outline=MUTED)
        draw.text(((x0 + x1) / 2, y1 + 20), xlabel, font=f, fill=MUTED, anchor="mt")
        draw.text((x0 - 34, (y0 + y1) / 2), ylabel, font=f, fill=MUTED, anchor="rm")

    def band(self, draw: ImageDraw.ImageDraw, lo: float, hi: float, fill) -> None:
        """A horizontal band between data values `lo` and `hi`."""
        _, v_hi = self.px(self.x[0], hi)
        _, v_lo = self.px(self.x[0], lo)
        draw.rectangle((self.box[0] + 1, float(v_hi), self.box[2] - 1, float(v_lo)), fill=fill)

    def hline(self, draw: ImageDraw.ImageDraw, value: float, fill, width: int = 2) -> float:
        """A horizontal line at data value `value`; returns its pixel row."""
        v = float(self.px(self.x[0], value)[1])
        draw.line([(self.box[0], v), (self.box[2], v)], fill=fill, width=width)
        return v

    def line(self, draw: ImageDraw.ImageDraw, x, y, fill, width: int = 2) -> None:
        """A polyline through the data points (x, y); NaN values are left out."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        keep = np.isfinite(x) & np.isfinite(y)
        if keep.sum() >= 2:
            u, v = self.px(x[keep], y[keep])
            draw.line(list(zip(u.tolist(), v.tolist())), fill=fill, width=width, joint="curve")
