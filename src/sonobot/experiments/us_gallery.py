"""``sonobot experiment us-gallery``: a labelled grid of simulated B-mode images.

Shows what the ultrasound simulator produces, so a person can judge that it looks like
ultrasound: the probe in air (black), partly lifted, light (1 N) and firm (10 N) contact,
the template, on target and 5/10/20 mm off target (with the MI reward relative to the
template), the other phantoms' target views and the spine phantom with acoustic shadows.
Every panel is the simulator's output at 128x128 over 40 mm x 60 mm (lateral x depth).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.sim.phantoms import get_phantom
from sonobot.ultrasound import (
    TEMPLATE_FORCE_N,
    TemplateMatcher,
    UltrasoundConfig,
    UltrasoundSimulator,
    pressed_pose,
    template_pose,
)

MAIN_PHANTOM = "phantom1"
COLUMNS = 5


@dataclass(frozen=True)
class Panel:
    """One image of the grid."""

    title: str
    """Label drawn above the image."""
    image: np.ndarray
    """(H, W) uint8 B-mode image, rows = depth."""


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment us-gallery``."""

    seed: int = 0
    """Speckle seed of the simulated tissue."""
    out: str = "results/us_gallery.png"
    """PNG file to write."""


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def panels(seed: int = 0, config: UltrasoundConfig | None = None) -> list[Panel]:
    """The gallery's images, in reading order."""
    cfg = config if config is not None else UltrasoundConfig()
    full = np.ones(cfg.contact_rays, dtype=bool)
    sim = UltrasoundSimulator(MAIN_PHANTOM, cfg, seed=seed)
    tmpl = sim.image(template_pose(MAIN_PHANTOM), full, TEMPLATE_FORCE_N)
    matcher = TemplateMatcher(tmpl)

    def shot(title: str, pose, contact=full, force: float = TEMPLATE_FORCE_N, target=sim) -> Panel:
        img = target.image(pose, contact, force)
        if target is sim:
            title += f"\nMI {matcher.similarity(img):.2f} (rel. {matcher.relative(img):.2f})"
        return Panel(title, img)

    partial = np.arange(cfg.contact_rays) >= cfg.contact_rays * 0.4  # -x 40% of the face lifted
    out = [
        shot(f"{MAIN_PHANTOM}: in air\n(no contact)", pressed_pose(MAIN_PHANTOM), np.zeros(cfg.contact_rays, bool)),
        shot("partial contact\n(-x 40% lifted)", pressed_pose(MAIN_PHANTOM), partial),
        shot("light contact\n(1 N)", pressed_pose(MAIN_PHANTOM, 1.0), force=1.0),
        shot("firm contact\n(10 N)", pressed_pose(MAIN_PHANTOM, 10.0), force=10.0),
        Panel(f"template\n({MAIN_PHANTOM}, {TEMPLATE_FORCE_N:g} N)", tmpl),
        shot("on target\n(0.5 mm off)", pressed_pose(MAIN_PHANTOM, dx=0.0005)),
    ]
    out += [shot(f"{mm} mm off target", pressed_pose(MAIN_PHANTOM, dx=mm * 1e-3)) for mm in (5, 10, 20)]
    out.append(shot("5 mm off in elevation", pressed_pose(MAIN_PHANTOM, dy=0.005)))
    for name in ("phantom2", "phantom3"):
        other = UltrasoundSimulator(name, cfg, seed=seed)
        out.append(shot(f"{name}: target view\n({get_phantom(name).shape})", template_pose(name), target=other))
    spine = UltrasoundSimulator("spine", cfg, seed=seed)
    out.append(shot("spine: along the midline\n(spinous process, shadow)", pressed_pose("spine"), target=spine))
    out.append(shot("spine: transverse\n(process + laminae)", pressed_pose("spine", yaw=np.pi / 2), target=spine))
    off_midline = pressed_pose("spine", dy=0.012)
    out.append(shot("spine: 12 mm off midline\n(lamina, vertebral body)", off_midline, target=spine))
    return out


def render(items: list[Panel], path: Path, config: UltrasoundConfig) -> None:
    """Write the panels as a labelled grid PNG (depth and lateral axes in mm)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = -(-len(items) // COLUMNS)
    w_mm, d_mm = config.width_m * 1e3, config.depth_m * 1e3
    fig, axes = plt.subplots(rows, COLUMNS, figsize=(2.6 * COLUMNS, 4.0 * rows), squeeze=False)
    for ax in axes.flat[len(items) :]:
        ax.axis("off")
    for ax, panel in zip(axes.flat, items):
        extent = (-w_mm / 2, w_mm / 2, d_mm, 0)
        ax.imshow(panel.image, cmap="gray", vmin=0, vmax=255, extent=extent, interpolation="nearest")
        ax.set_title(panel.title, fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_xlabel("lateral (mm)", fontsize=6)
        ax.set_ylabel("depth (mm)", fontsize=6)
    fig.suptitle("Simulated B-mode (convolution model, 128x128, 40 x 60 mm)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, facecolor="white")
    plt.close(fig)


def run(args) -> int:
    config_from_args(args, Config)
    cfg = UltrasoundConfig()
    path = Path(args.out)
    render(panels(seed=int(args.seed), config=cfg), path, cfg)
    print(f"wrote {path}")
    return 0
