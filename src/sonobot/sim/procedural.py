"""Procedural phantoms: an outer shape, a size and a lesion drawn from one integer seed.

:func:`procedural_phantom` turns a seed into a :class:`~sonobot.sim.phantoms.PhantomSpec`: the
outer shape one of box, ellipsoid, cylinder and a bumpy top (a box with smooth ellipsoidal bumps
rising through it; :data:`SHAPES`), each extent :data:`BASE_SIZE` scaled by a factor in
:data:`SIZE_SCALE` (±40%; the curved shapes no taller than :data:`CURVED_HEIGHT` of their half
width), one lesion of drawn radius, lateral position (where the surface under the probe face is
gentle enough to image, :data:`FACE_RELIEF`, and on a bumpy top where it holds on one part
of the solid, :func:`face_on_one_part`) and depth below the surface (:data:`LESION_DEPTH`), hypo- or hyperechoic, and the nominal stiffness,
friction and colour. The same seed gives the same phantom, on any machine.

The seeds fall in two ranges that never meet (:data:`SEED_RANGES`): ``"procedural"`` draws
from the training range, ``"procedural_heldout"`` from the held-out one, so that a policy trained
on the first meets only phantoms it never saw in the second (``ScanConfig.phantom``). Each seed
is its own generator stream (``np.random.default_rng([STREAM, seed])``); two seeds giving the
same phantom would need equal draws of continuous parameters.

>>> spec = procedural_phantom(7)
>>> spec == procedural_phantom(7), spec.name, spec.shape in SHAPES
(True, 'procedural7', True)
"""

from __future__ import annotations

import math

import numpy as np

from sonobot.sim.phantoms import PhantomSpec, TissueRegion

SHAPES: tuple[str, ...] = ("box", "ellipsoid", "cylinder", "bumpy")
"""Outer shapes drawn (equally likely)."""
BASE_SIZE = (0.14, 0.11, 0.06)
"""Extents (x, y, z) in metres that the size scales (the built-in phantoms' middle)."""
SIZE_SCALE = (0.6, 1.4)
"""Range of the factor, drawn per axis, on BASE_SIZE: ±40%."""
LESION_RADIUS = (0.007, 0.010)
"""Range (m) of the lesion's semi-axis along x (its y and z semi-axes are 0.8 and 0.7 of it, as
the built-ins' lesions)."""
LESION_DEPTH = (0.012, 0.035)
"""Range (m) of the lesion centre's depth below the surface above it (kept at least 4 mm clear
of the table and of the surface)."""
LESION_SPREAD = 0.5
"""Largest lateral offset of the lesion, as a fraction of the half extents (x and y)."""
FACE_REACH = 0.022
"""Half the probe face's width (20 mm) and a margin (m): where the lesion may lie, the surface
must hold the whole face at every yaw the phantom is placed with (±25° checked)."""
FACE_RELIEF = 0.0035
"""Most height change (m) under the face across the lesion (the dome's at its lesion: 2.8 mm)
that a lesion position may have: the flat face, held vertical, still couples over the array when
it presses. Positions are drawn until one holds (the gentlest of LESION_TRIES otherwise)."""
LESION_TRIES = 64
"""Lesion positions tried per phantom."""
CURVED_HEIGHT = 0.8
"""The ellipsoid's and the cylinder's height is at most this share of its smaller half width (a
taller one is lowered to it): steeper, no lesion position gives the face a couplable surface."""
BUMPS = (2, 4)
"""Range of the number of ellipsoidal bumps (inclusive) of a bumpy top."""
BUMP_RISE = (0.003, 0.01)
"""Range (m) of how high a bump rises above the box's top."""
BUMP_AXES = (0.15, 0.3)
"""Range of a bump's semi-axes in x and y as a share of the footprint's extents."""
BUMP_DEPTH = (1.5, 3.0)
"""Range of a bump's z semi-axis as a multiple of its rise: the larger, the steeper it leaves the top."""
BUMP_CLEARANCE = 0.004
"""Margin (m) on FACE_REACH of the disc that a lesion position's face must hold on one part of a
bumpy phantom's solid: the disc lies inside or outside each bump's ring, never across it
(:func:`face_on_one_part`)."""
BUMP_TRIES = 32
"""Draws of a bumpy phantom's bumps until one leaves a lesion position (the last draw otherwise)."""
STIFFNESS = (1.5, 6.0)
"""Range (N/mm) of the nominal stiffness (the paper's soft phantoms: about 1-6)."""
FRICTION = (0.05, 0.12)
"""Range of the nominal friction coefficient (couplant on gel)."""
COLOR_LOW, COLOR_HIGH = (0.75, 0.6, 0.55), (0.95, 0.82, 0.75)
"""Range of the RGB colour (the built-ins' skin tones)."""
VERSION = 2
"""Version of the draw: a seed's phantom changes with it (2: bumps no wider than 0.3 of the extents,
their hulls no wider than where they meet the top, lesions where the face holds on one part)."""
STREAM = 45
"""Entropy mixed into every seed's generator, apart from every other stream of the project."""
SEED_RANGES: dict[str, range] = {"procedural": range(0, 1_000_000), "procedural_heldout": range(1_000_000, 2_000_000)}
"""Phantom names that draw a procedural phantom per reset, and the seeds each draws from: the
training range and the held-out range, disjoint."""
MAX_FOOTPRINT_RADIUS = math.hypot(*(s * SIZE_SCALE[1] / 2 for s in BASE_SIZE[:2]))
"""Radius (m) of the circle that holds every procedural phantom's footprint."""


def procedural_phantom(seed: int) -> PhantomSpec:
    """The phantom of `seed` (an integer >= 0): shape, size, bumps, lesion, stiffness, friction
    and colour from its own generator; named ``procedural<seed>``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"a procedural phantom's seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng([STREAM, int(seed)])
    shape = SHAPES[int(rng.integers(len(SHAPES)))]
    sx, sy, h = (float(b * rng.uniform(*SIZE_SCALE)) for b in BASE_SIZE)
    if shape in ("ellipsoid", "cylinder"):
        h = min(h, CURVED_HEIGHT * min(sx, sy) / 2)
    def draw_bumps() -> tuple:
        return tuple(_bump(rng, sx, sy, h) for _ in range(int(rng.integers(BUMPS[0], BUMPS[1] + 1)))) if shape == "bumpy" else ()

    bumps = draw_bumps()
    size = (sx, sy, h)
    r = float(rng.uniform(*LESION_RADIUS))
    stiffness, friction = float(rng.uniform(*STIFFNESS)), float(rng.uniform(*FRICTION))
    color = (*(float(v) for v in rng.uniform(COLOR_LOW, COLOR_HIGH)), 1.0)
    echo = None if rng.random() < 0.6 else float(rng.uniform(1.8, 2.4))  # hypoechoic (the kind's default) or bright
    for attempt in range(BUMP_TRIES if shape == "bumpy" else 1):
        bumps = draw_bumps() if attempt else bumps
        draft = PhantomSpec(name=f"procedural{int(seed)}", shape=shape, size=size, bumps=bumps)
        tries = rng.uniform(-LESION_SPREAD, LESION_SPREAD, (LESION_TRIES, 2)) * (sx / 2, sy / 2)
        relief = np.array([face_relief(draft, x, y) if face_on_one_part(draft, x, y) else math.inf for x, y in tries])
        ok = np.flatnonzero(relief <= FACE_RELIEF)
        if ok.size:
            break
    x, y = (float(v) for v in tries[ok[0] if ok.size else int(np.argmin(relief))])
    top = float(draft.surface_height(x, y))
    clear = 0.7 * r + 0.004  # the lesion's z semi-axis and 4 mm to the surface and to the table
    depth = float(np.clip(rng.uniform(*LESION_DEPTH), clear, top - clear))
    lesion = TissueRegion("lesion", "ellipsoid", (x, y, top - depth), (r, 0.8 * r, 0.7 * r), echo)
    return PhantomSpec(name=draft.name, shape=shape, size=size, stiffness=stiffness, friction=friction, color=color,
                       regions=(lesion,), bumps=bumps)


def _bump(rng: np.random.Generator, sx: float, sy: float, h: float) -> tuple[float, ...]:
    """One bump (cx, cy, cz, ax, ay, az) of a bumpy top of extents sx, sy and height h."""
    ax, ay = (float(rng.uniform(*BUMP_AXES) * s) for s in (sx, sy))
    cx, cy = float(rng.uniform(-1, 1) * (sx / 2 - ax)), float(rng.uniform(-1, 1) * (sy / 2 - ay))
    rise = float(rng.uniform(*BUMP_RISE))
    az = float(rng.uniform(*BUMP_DEPTH) * rise)
    return (cx, cy, h + rise - az, ax, ay, az)


def face_on_one_part(spec: PhantomSpec, x: float, y: float) -> bool:
    """Whether the disc of radius FACE_REACH + BUMP_CLEARANCE at (x, y) (m, phantom frame) lies
    inside or outside each bump ring of `spec` (:meth:`~sonobot.sim.phantoms.PhantomSpec.bump_rings`),
    never across one: pressed there, the face meets each part of the solid from above only."""
    radius = FACE_REACH + BUMP_CLEARANCE
    a = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    disc = np.stack([x + radius * np.cos(a), y + radius * np.sin(a)])
    for cx, cy, rx, ry in spec.bump_rings():
        inside = ((disc[0] - cx) / rx) ** 2 + ((disc[1] - cy) / ry) ** 2 <= 1
        ring_in_disc = np.hypot(cx + rx * np.cos(a) - x, cy + ry * np.sin(a) - y) <= radius
        if not inside.all() and (inside.any() or ring_in_disc.any()):
            return False
    return True


def face_relief(spec: PhantomSpec, x: float, y: float) -> float:
    """The most height change (m) of `spec`'s surface along a face of half width FACE_REACH centred
    on (x, y) (m, phantom frame) at yaws within ±25°; inf where the face leaves the top."""
    s = np.linspace(-FACE_REACH, FACE_REACH, 9)
    yaw = np.radians(np.linspace(-25, 25, 5))
    px, py = x + s[None, :] * np.cos(yaw)[:, None], y - s[None, :] * np.sin(yaw)[:, None]
    z = np.asarray(spec.surface_height(px, py))
    return float(np.max(z.max(axis=1) - z.min(axis=1))) if np.all(np.isfinite(z)) else math.inf


def seed_range(name: str) -> range:
    """The seeds of the procedural set `name` (:data:`SEED_RANGES`); ValueError naming the sets otherwise."""
    if name not in SEED_RANGES:
        raise ValueError(f"procedural phantom set must be one of {sorted(SEED_RANGES)}, got {name!r}")
    return SEED_RANGES[name]
