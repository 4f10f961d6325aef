"""Soft phantoms as data: outer shape, contact properties and internal tissue structure.

A phantom is described in its own frame: origin at the centre of its footprint on the
table top, z up (metres), x along its length. Everything inside it (lesions, bone) is
given in that frame, so images and targets follow the phantom when it moves.

Users define their own phantoms by building a :class:`PhantomSpec`; the built-in ones
(the paper's three phantoms with a lesion, and a lumbar-spine phantom) are in
:data:`PHANTOMS`.

>>> spec = get_phantom("phantom1")
>>> round(spec.surface_height(0.0, 0.0), 3)
0.06
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

OuterShape = Literal["box", "tiered", "dome", "ellipsoid", "cylinder", "bumpy"]
RegionShape = Literal["ellipsoid", "box", "cylinder_x", "cylinder_y"]
TissueKind = Literal["lesion", "inclusion", "bone", "vessel"]

OUTER_SHAPES: tuple[str, ...] = ("box", "tiered", "dome", "ellipsoid", "cylinder", "bumpy")
MESH_SHAPES: tuple[str, ...] = ("ellipsoid", "cylinder", "bumpy")
"""Outer shapes whose body is a triangle mesh of their surface height (:meth:`PhantomSpec.surface_mesh`):
the procedural phantoms' (:mod:`sonobot.sim.procedural`)."""
MESH_GRID = 41
"""Vertices per side of the grid a mesh shape's surface is sampled on (a cell of about 5 mm on the
largest procedural phantom: the mesh lies within 0.05 mm of the analytic surface the US image uses)."""
CAP_FOOT = 0.0005
"""Height (m) above the box's top under which a bump's cap points are left out of its hull (its
ring at the top stands for them): nearly coplanar facets there break the hull's shrinking."""
TIER_FRACTION = (0.55, 0.6, 0.6)
"""For "tiered": the plateau's share of the footprint (x, y) and the lower tier's share of the height."""
REGION_SHAPES: tuple[str, ...] = ("ellipsoid", "box", "cylinder_x", "cylinder_y")
TISSUE_KINDS: tuple[str, ...] = ("lesion", "inclusion", "bone", "vessel")

STIFFNESS_RANGE_N_PER_MM = (0.2, 50.0)
"""Accepted surface stiffness (N/mm). The paper's soft phantoms are about 1-6 N/mm."""


def _check_vec(name: str, value, n: int, positive: bool = False) -> tuple[float, ...]:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {n} finite numbers, got {value!r}")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0 in every component, got {value!r}")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class TissueRegion:
    """One internal structure of a phantom (axis-aligned in the phantom frame)."""

    kind: TissueKind
    """Tissue type: "lesion" (target, hypoechoic unless `echogenicity` says otherwise),
    "inclusion" (non-target mass), "bone" (bright rim, acoustic shadow), "vessel" (anechoic)."""
    shape: RegionShape
    """"ellipsoid" (semi-axes = half_extents), "box", or an elliptic cylinder whose axis
    runs along x ("cylinder_x": half-length half_extents[0], semi-axes half_extents[1:])
    or along y ("cylinder_y": half-length half_extents[1], semi-axes half_extents[0], [2])."""
    center: tuple[float, float, float]
    """Centre (x, y, z) in metres, phantom frame."""
    half_extents: tuple[float, float, float]
    """Half sizes (x, y, z) in metres; see `shape` for cylinders."""
    echogenicity: float | None = None
    """Mean scatter amplitude relative to background tissue (1.0); None = the default
    of `kind` (lesion 0.35, inclusion 1.8, bone 0.1 inside with a specular rim, vessel 0.02)."""

    def __post_init__(self) -> None:
        if self.kind not in TISSUE_KINDS:
            raise ValueError(f"TissueRegion.kind must be one of {TISSUE_KINDS}, got {self.kind!r}")
        if self.shape not in REGION_SHAPES:
            raise ValueError(f"TissueRegion.shape must be one of {REGION_SHAPES}, got {self.shape!r}")
        object.__setattr__(self, "center", _check_vec("TissueRegion.center", self.center, 3))
        object.__setattr__(
            self, "half_extents", _check_vec("TissueRegion.half_extents", self.half_extents, 3, True)
        )
        if self.echogenicity is not None and not (0.0 <= self.echogenicity <= 10.0):
            raise ValueError(
                f"TissueRegion.echogenicity must be in [0, 10] or None, got {self.echogenicity!r}"
            )

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Boolean mask: which of `points` (..., 3), metres, phantom frame, lie inside."""
        d = (np.asarray(points, dtype=np.float64) - np.asarray(self.center)) / np.asarray(
            self.half_extents
        )
        if self.shape == "ellipsoid":
            return np.einsum("...i,...i->...", d, d) <= 1.0
        if self.shape == "box":
            return np.all(np.abs(d) <= 1.0, axis=-1)
        if self.shape == "cylinder_x":
            return (np.abs(d[..., 0]) <= 1.0) & (d[..., 1] ** 2 + d[..., 2] ** 2 <= 1.0)
        # cylinder_y
        return (np.abs(d[..., 1]) <= 1.0) & (d[..., 0] ** 2 + d[..., 2] ** 2 <= 1.0)


@dataclass(frozen=True)
class PhantomSpec:
    """A soft ultrasound phantom: outer shape, contact properties and interior.

    Outer shapes (PyBullet boxes and spheres, whose contacts with the flat probe face are
    reliable; origin at the footprint centre on the table): "box" (size = full extents
    x, y, z), "tiered" (a lower block of the full footprint and 60% of the height with a
    centred plateau on top, see TIER_FRACTION), "dome" (a spherical cap of base diameter
    size[0] and height size[2]). Cylinders are not offered as Bullet primitives: Bullet's
    cylinder-box contact manifolds are erratic and break the force-indentation law.

    The mesh shapes (:data:`MESH_SHAPES`, the procedural phantoms') collide as convex hulls
    (:meth:`convex_parts`) and are drawn as a mesh of their surface height (:meth:`surface_mesh`):
    "ellipsoid" (a half ellipsoid of semi-axes size/2 in x, y and height size[2]), "cylinder" (a
    half elliptic cylinder lying along x: length size[0], width size[1], height size[2]) and
    "bumpy" (a box of height size[2] under the ellipsoidal `bumps` that rise through its top).
    Convex solids, not a triangle mesh of the surface: under the soft contact the probe sinks
    millimetres into the tissue, and through a mesh's thin shell (measured: 30 mm deep, 1 N).
    """

    name: str
    """Identifier, used in file names and the CLI."""
    shape: OuterShape
    """Outer shape: "box", "tiered" or "dome"."""
    size: tuple[float, float, float]
    """Full extents (x, y, z) in metres; z is the height of the top above the table."""
    stiffness: float = 3.0
    """Surface contact stiffness in N/mm (force per indentation); paper-like 1-6 N/mm."""
    damping: float = 60.0
    """Surface contact damping in N·s/m."""
    friction: float = 0.08
    """Sliding (Coulomb) friction coefficient: low, as with ultrasound couplant (0.05-0.1)."""
    color: tuple[float, float, float, float] = (0.93, 0.78, 0.68, 1.0)
    """RGBA colour in [0, 1] as the camera sees it."""
    regions: tuple[TissueRegion, ...] = ()
    """Internal structures (phantom frame)."""
    target_region: int = 0
    """Index into `regions` of the imaging target (its centre defines the target view)."""
    bumps: tuple[tuple[float, float, float, float, float, float], ...] = ()
    """Only for "bumpy": ellipsoids (centre x, y, z, semi-axes x, y, z in metres, phantom frame),
    each within the footprint, centred below the box's top and rising through it; the top is the
    highest of the box and the bumps."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"PhantomSpec.name must be a non-empty string, got {self.name!r}")
        if self.shape not in OUTER_SHAPES:
            raise ValueError(f"PhantomSpec.shape must be one of {OUTER_SHAPES}, got {self.shape!r}")
        size = _check_vec("PhantomSpec.size", self.size, 3, positive=True)
        if not all(0.01 <= s <= 0.5 for s in size):
            raise ValueError(f"PhantomSpec.size must be within [0.01, 0.5] m per axis, got {size}")
        object.__setattr__(self, "size", size)
        lo, hi = STIFFNESS_RANGE_N_PER_MM
        if not (math.isfinite(self.stiffness) and lo <= self.stiffness <= hi):
            raise ValueError(f"PhantomSpec.stiffness must be in [{lo}, {hi}] N/mm, got {self.stiffness!r}")
        if not (math.isfinite(self.damping) and 0.0 <= self.damping <= 5000.0):
            raise ValueError(f"PhantomSpec.damping must be in [0, 5000] N·s/m, got {self.damping!r}")
        if not (math.isfinite(self.friction) and 0.0 <= self.friction <= 2.0):
            raise ValueError(f"PhantomSpec.friction must be in [0, 2], got {self.friction!r}")
        color = _check_vec("PhantomSpec.color", self.color, 4)
        if not all(0.0 <= c <= 1.0 for c in color):
            raise ValueError(f"PhantomSpec.color must be RGBA in [0, 1], got {self.color!r}")
        object.__setattr__(self, "color", color)
        bumps = tuple(_check_vec(f"PhantomSpec.bumps[{k}]", b, 6) for k, b in enumerate(self.bumps))
        if bumps and self.shape != "bumpy":
            raise ValueError(f"PhantomSpec.bumps belong to the shape 'bumpy', got them on {self.shape!r}")
        for k, (cx, cy, cz, ax, ay, az) in enumerate(bumps):
            if not (min(ax, ay, az) > 0 and abs(cx) + ax <= size[0] / 2 + 1e-9 and abs(cy) + ay <= size[1] / 2 + 1e-9
                    and cz < size[2] < cz + az):
                raise ValueError(f"PhantomSpec.bumps[{k}] must have positive semi-axes, lie within the footprint and be "
                                 f"centred below the top ({size[2]} m) and rise above it, got {bumps[k]}")
        object.__setattr__(self, "bumps", bumps)
        regions = tuple(self.regions)
        for r in regions:
            if not isinstance(r, TissueRegion):
                raise ValueError(f"PhantomSpec.regions must hold TissueRegion, got {type(r).__name__}")
        object.__setattr__(self, "regions", regions)
        if regions and not (0 <= self.target_region < len(regions)):
            raise ValueError(
                f"PhantomSpec.target_region must index regions (0..{len(regions) - 1}), got {self.target_region}"
            )
        if regions:
            c = np.asarray(regions[self.target_region].center)
            if self.surface_height(c[0], c[1]) <= c[2]:
                raise ValueError(
                    f"PhantomSpec.regions[{self.target_region}] (the target) must lie inside the phantom, "
                    f"centre {tuple(c)} is above the surface"
                )

    # ------------------------------------------------------------------ geometry
    @property
    def stiffness_n_per_m(self) -> float:
        """Contact stiffness in N/m (PyBullet's unit)."""
        return self.stiffness * 1000.0

    @property
    def curvature_radius(self) -> float:
        """Radius (m) of the sphere whose cap is a "dome"; inf for the flat-topped shapes."""
        sx, _, h = self.size
        if self.shape != "dome":
            return math.inf
        return ((sx / 2.0) ** 2 + h**2) / (2.0 * h)

    def boxes(self) -> list[tuple[float, ...]] | None:
        """The boxes (cx, cy, cz, hx, hy, hz in m, phantom frame) making up a flat-topped
        shape; None for the dome."""
        sx, sy, h = self.size
        if self.shape == "box":
            return [(0.0, 0.0, h / 2, sx / 2, sy / 2, h / 2)]
        if self.shape == "tiered":
            fx, fy, fz = TIER_FRACTION
            h0 = fz * h
            return [(0.0, 0.0, h0 / 2, sx / 2, sy / 2, h0 / 2), (0.0, 0.0, (h0 + h) / 2, fx * sx / 2, fy * sy / 2, (h - h0) / 2)]
        return None

    def surface_height(self, x, y):
        """Height (m) of the top surface above the table at (x, y), phantom frame.

        Vectorized; returns -inf outside the footprint.
        """
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        sx, sy, h = self.size
        if self.shape == "box":
            inside = (np.abs(x) <= sx / 2) & (np.abs(y) <= sy / 2)
            z = np.full(np.broadcast(x, y).shape, h)
        elif self.shape == "tiered":
            fx, fy, fz = TIER_FRACTION
            inside = (np.abs(x) <= sx / 2) & (np.abs(y) <= sy / 2)
            plateau = (np.abs(x) <= fx * sx / 2) & (np.abs(y) <= fy * sy / 2)
            z = np.where(plateau, h, fz * h)
        elif self.shape == "dome":
            r = self.curvature_radius
            rho2 = x * x + y * y
            inside = rho2 <= (sx / 2) ** 2
            z = (h - r) + np.sqrt(np.maximum(r * r - rho2, 0.0))
        elif self.shape == "ellipsoid":
            rho2 = (2 * x / sx) ** 2 + (2 * y / sy) ** 2
            inside = rho2 <= 1.0
            z = h * np.sqrt(np.maximum(1.0 - rho2, 0.0))
        elif self.shape == "cylinder":
            inside = (np.abs(x) <= sx / 2) & (np.abs(y) <= sy / 2)
            z = h * np.sqrt(np.maximum(1.0 - (2 * y / sy) ** 2, 0.0)) + 0.0 * x
        else:  # bumpy
            inside = (np.abs(x) <= sx / 2) & (np.abs(y) <= sy / 2)
            z = np.full(np.broadcast(x, y).shape, h)
            for cx, cy, cz, ax, ay, az in self.bumps:
                rho2 = ((x - cx) / ax) ** 2 + ((y - cy) / ay) ** 2
                z = np.maximum(z, np.where(rho2 < 1, cz + az * np.sqrt(np.maximum(1 - rho2, 0.0)), -np.inf))
        out = np.where(inside, z, -np.inf)
        return float(out) if out.ndim == 0 else out

    def bump_rings(self) -> list[tuple[float, float, float, float]]:
        """Where each bump of a bumpy shape meets the box's top: the ellipses (cx, cy, rx, ry) in
        metres, phantom frame (empty for the other shapes)."""
        h = self.size[2]
        return [(cx, cy, ax * s, ay * s) for cx, cy, cz, ax, ay, az in self.bumps
                for s in [math.sqrt(max(1.0 - ((h - cz) / az) ** 2, 0.0))]]

    def convex_parts(self, n: int = MESH_GRID) -> list[np.ndarray]:
        """A mesh shape's solid as convex parts, each given by points (N, 3) in metres, phantom
        frame, whose hull it is: the ellipsoid's and the cylinder's one (its surface_mesh's
        vertices); the bumpy shape's box and each bump as its cap above the box's top on a
        vertical prism down to the table (its :meth:`bump_rings` ellipse). Bullet resolves a
        penetration of a hull along the shortest way out: a bump buried wider than its ring
        pushed a face pressed beside it sideways (2 of 3 contacts, the vertical stiffness a third
        and the probe 20 mm deep at 12 N); the prism's walls rise where the surface does."""
        if self.shape != "bumpy":
            return [self.surface_mesh(n)[0]]
        sx, sy, h = self.size
        parts = [np.array([(i * sx / 2, j * sy / 2, k) for i in (-1, 1) for j in (-1, 1) for k in (0.0, h)])]
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi / 2, n // 2), indexing="ij")
        ring = np.linspace(0, 2 * np.pi, n, endpoint=False)
        for (cx, cy, cz, ax, ay, az), (_, _, rx, ry) in zip(self.bumps, self.bump_rings()):
            pts = np.stack([cx + ax * np.cos(u) * np.cos(v), cy + ay * np.sin(u) * np.cos(v), cz + az * np.sin(v)], -1).reshape(-1, 3)
            walls = [np.stack([cx + rx * np.cos(ring), cy + ry * np.sin(ring), np.full(n, z)], -1) for z in (0.0, h)]
            parts.append(np.unique(np.round(np.concatenate([pts[pts[:, 2] > h + CAP_FOOT], *walls]), 9), axis=0))
        return parts

    def surface_mesh(self, n: int = MESH_GRID) -> tuple[np.ndarray, np.ndarray]:
        """A mesh shape's surface as triangles: vertices (V, 3) in metres, phantom frame, and
        indices (T, 3): the top sampled on an n x n grid over the footprint (the ellipsoid's
        mapped onto its ellipse), walls from its rim down to the table and the bottom."""
        if self.shape not in MESH_SHAPES:
            raise ValueError(f"surface_mesh is for the mesh shapes {MESH_SHAPES}, not {self.shape!r}")
        sx, sy, _ = self.size
        u, v = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
        if self.shape == "ellipsoid":  # the square onto the disc (elliptical grid mapping), rim on the ellipse
            u, v = u * np.sqrt(1 - v**2 / 2), v * np.sqrt(1 - u**2 / 2)
        x, y = u * sx / 2, v * sy / 2
        z = np.maximum(self.surface_height(x * (1 - 1e-9), y * (1 - 1e-9)), 0.0)
        top = np.stack([x, y, z], axis=-1).reshape(-1, 3)
        idx = np.arange(n * n).reshape(n, n)
        a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
        tris = [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]  # counter-clockwise seen from above
        rim = np.concatenate([idx[:, 0], idx[-1, 1:], idx[-2::-1, -1], idx[0, -2:0:-1]])  # counter-clockwise loop
        base = top[rim] * np.array([1.0, 1.0, 0.0])
        low = n * n + np.arange(len(rim))
        nxt = np.roll(np.arange(len(rim)), -1)
        tris += [np.stack([rim, low, low[nxt]], 1), np.stack([rim, low[nxt], rim[nxt]], 1)]  # walls, facing out
        centre = n * n + len(rim)
        tris.append(np.stack([low[nxt], low, np.full(len(rim), centre)], 1))  # the bottom, facing down
        vertices = np.concatenate([top, base, [[0.0, 0.0, 0.0]]])
        tris = np.concatenate(tris)
        area = np.linalg.norm(np.cross(vertices[tris[:, 1]] - vertices[tris[:, 0]], vertices[tris[:, 2]] - vertices[tris[:, 0]]), axis=1)
        return vertices, tris[area > 1e-10].astype(np.int32)  # no walls where the rim meets the table

    def face_contact(self, points: np.ndarray, tolerance: float = 0.0005) -> np.ndarray:
        """Coupling in [0, 1] of probe-face points (n, 3), metres, phantom frame: 1 where a
        point is at or below the surface (pressed in), falling to 0 at `tolerance` (m) above."""
        pts = np.asarray(points, dtype=np.float64)
        h = self.surface_height(pts[:, 0], pts[:, 1])
        return np.clip((h - pts[:, 2] + tolerance) / tolerance, 0.0, 1.0)

    @property
    def target_center(self) -> np.ndarray:
        """Centre (m, phantom frame) of the target region; the footprint centre at mid height if none."""
        if self.regions:
            return np.asarray(self.regions[self.target_region].center, dtype=float)
        return np.array([0.0, 0.0, self.size[2] / 2])

    @property
    def target_surface_point(self) -> np.ndarray:
        """The surface point above the target (m, phantom frame): where the probe should press."""
        c = self.target_center
        return np.array([c[0], c[1], float(self.surface_height(c[0], c[1]))])

    @property
    def footprint_radius(self) -> float:
        """Radius (m) of the circle around the origin that holds the footprint."""
        sx, sy, _ = self.size
        if self.shape == "dome":
            return sx / 2
        return max(sx, sy) / 2 if self.shape == "ellipsoid" else math.hypot(sx / 2, sy / 2)

    def with_stiffness(self, stiffness: float) -> "PhantomSpec":
        """A copy with another surface stiffness (N/mm)."""
        return replace(self, stiffness=float(stiffness))


def _lesion(x: float, y: float, z: float, r: float, echo: float | None = None) -> TissueRegion:
    return TissueRegion("lesion", "ellipsoid", (x, y, z), (r, r * 0.8, r * 0.7), echo)


def yaw_symmetry(spec: PhantomSpec) -> int:
    """Order of the shape's symmetry about z (0 = any yaw looks the same: the dome and a round
    ellipsoid; 1: none, the bumpy top)."""
    sx, sy, _ = spec.size
    square = math.isclose(sx, sy, rel_tol=1e-6)
    if spec.shape == "dome" or (spec.shape == "ellipsoid" and square):
        return 0
    if spec.shape == "bumpy":
        return 1
    return 4 if square and spec.shape != "cylinder" else 2


PHANTOMS: dict[str, PhantomSpec] = {
    # Phantom 1: a rectangular block with one hypoechoic lesion off-centre and a bright inclusion.
    "phantom1": PhantomSpec(
        name="phantom1",
        shape="box",
        size=(0.14, 0.10, 0.06),
        stiffness=3.0,
        color=(0.93, 0.78, 0.68, 1.0),
        regions=(
            _lesion(0.02, 0.0, 0.032, 0.008),
            TissueRegion("inclusion", "ellipsoid", (-0.035, 0.015, 0.025), (0.006, 0.006, 0.005)),
        ),
    ),
    # Phantom 2: a tiered block (plateau on a wider base) with a deeper hyperechoic lesion.
    "phantom2": PhantomSpec(
        name="phantom2",
        shape="tiered",
        size=(0.16, 0.12, 0.065),
        stiffness=2.0,
        color=(0.85, 0.70, 0.62, 1.0),
        regions=(
            _lesion(-0.02, 0.0, 0.035, 0.009, echo=2.2),
            TissueRegion("vessel", "cylinder_x", (0.0, 0.02, 0.022), (0.07, 0.004, 0.004)),
        ),
    ),
    # Phantom 3: a dome (spherical cap) with a hypoechoic lesion 15 mm off its axis (along y):
    # the dome looks the same at every yaw, so no camera can tell where the lesion lies
    # better than its arc (docs/results.md, Table I, "The phantom's yaw").
    "phantom3": PhantomSpec(
        name="phantom3",
        shape="dome",
        size=(0.14, 0.14, 0.055),
        stiffness=4.5,
        color=(0.80, 0.66, 0.70, 1.0),
        regions=(_lesion(0.0, 0.015, 0.03, 0.01),),
    ),
    # Lumbar-spine phantom: a block with three vertebrae (body + spinous process) along x.
    "spine": PhantomSpec(
        name="spine",
        shape="box",
        size=(0.18, 0.11, 0.07),
        stiffness=5.0,
        color=(0.88, 0.74, 0.66, 1.0),
        regions=tuple(
            reg
            for i, x in enumerate((-0.05, 0.0, 0.05))
            for reg in (
                # spinous process: bone close under the skin, centred under the midline
                TissueRegion("bone", "box", (x, 0.0, 0.045), (0.008, 0.004, 0.008)),
                # laminae: two bone plates either side, a little deeper
                TissueRegion("bone", "box", (x, -0.02, 0.035), (0.012, 0.008, 0.003)),
                TissueRegion("bone", "box", (x, 0.02, 0.035), (0.012, 0.008, 0.003)),
                # vertebral body: deep, large
                TissueRegion("bone", "cylinder_y", (x, 0.0, 0.012), (0.014, 0.02, 0.008)),
            )
        ),
        target_region=4,  # the middle vertebra's spinous process
    ),
}
"""Built-in phantoms. "phantom1".."phantom3": the paper's three shapes with a lesion; "spine"."""

PAPER_PHANTOMS: tuple[str, ...] = ("phantom1", "phantom2", "phantom3")

PHANTOM_SETS: dict[str, tuple[str, ...]] = {"random": PAPER_PHANTOMS, "any": tuple(PHANTOMS), "flat": ("phantom1", "phantom2", "spine")}
"""Names that draw one phantom per reset: "random" (one of the paper's three), "any" (one of
every built-in phantom, the spine included), "flat" (the flat-topped ones: all but the dome)."""


def get_phantom(name_or_spec: str | PhantomSpec) -> PhantomSpec:
    """Resolve a phantom name (see :data:`PHANTOMS`) or pass a spec through."""
    if isinstance(name_or_spec, PhantomSpec):
        return name_or_spec
    if name_or_spec not in PHANTOMS:
        raise ValueError(
            f"phantom must be one of {sorted(PHANTOMS)} or a PhantomSpec, got {name_or_spec!r}"
        )
    return PHANTOMS[name_or_spec]


__all__ = [
    "PHANTOMS",
    "PAPER_PHANTOMS",
    "PHANTOM_SETS",
    "PhantomSpec",
    "TissueRegion",
    "get_phantom",
]
