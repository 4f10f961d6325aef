"""Fast B-mode image of a phantom's interior under a linear probe (convolution model).

Frames:

* **phantom frame** (see :mod:`sonobot.sim.phantoms`): origin at the footprint centre on the
  table top, z up, metres. All tissue (regions, surface, speckle) is defined here, so the image
  follows a moving phantom when the caller passes the probe pose relative to the phantom.
* **probe frame**: origin at the centre of the probe face; z is the probe axis pointing *away*
  from the tissue (imaging goes along −z); x is the lateral (array) direction; y the elevation.
  The image is the plane y = 0 of this frame: column j is the scanline at lateral offset
  ``x_j = (j + 0.5) * width / W - width / 2``, row i lies at depth ``(i + 0.5) * depth / H``.

The model is the convolution approach of Bürger et al. (2013) and Salehi et al. (2015):

1. sample the image plane in the phantom frame; where the face is pressed below the surface,
   each scanline's tissue column (face to table) is the undeformed column compressed
   uniformly (soft tissue: pressing moves shallow structures little, the table fully); label
   each sample by tissue class (outside, table, background, or one of the phantom's regions,
   later regions on top);
2. transmission down each scanline: a running sum of the two-way attenuation of each sample's
   tissue and of log(1 - r^2) at each boundary (r: pressure reflection from the impedance
   jump), so bone gives a bright rim and a full shadow;
3. complex echo = transmission x (echogenicity x tissue-fixed complex Gaussian scatterer +
   specular boundary echo |r|);
4. separable PSF (Gaussian lateral beam, Gaussian envelope of the Gabor pulse at baseband)
   applied as two precomputed banded matrices; envelope = |.|;
5. time-gain compensation, per-scanline coupling (contact rays interpolated to the scanlines
   and smoothed laterally, times a force factor; a scanline with more than ``max_gap_mm`` of
   air under the face carries nothing), log compression with a fixed calibrated gain (no
   per-frame normalisation, so no coupling means a black frame), uint8.

The scatterer field is fixed to the tissue: each sample takes the complex Gaussian amplitude
of the cubic cell (edge ``scatterer_cell_mm``) of the phantom frame it falls in, found by
tabulation hashing (XOR of seeded per-axis random tables) into a seeded amplitude table. It has
no visible period (per-axis period 2**14 cells, 8 m at 0.5 mm), and the same seed and pose
give the same image.
"""

from __future__ import annotations

import math

import numpy as np

from sonobot.sim.phantoms import PhantomSpec, get_phantom
from sonobot.ultrasound.config import UltrasoundConfig

LABEL_OUTSIDE, LABEL_TABLE, LABEL_BACKGROUND = 0, 1, 2
"""Tissue labels of the media that are not regions; region k of the phantom has label 3 + k."""
FIRST_REGION_LABEL = 3

_SCATTER_TABLE_BITS = 16  # 65,536 complex amplitudes (512 KiB), indexed by a hash of the cell
_AXIS_TABLE_BITS = 14  # per-axis tables cover 2**14 cells (8 m at 0.5 mm): far beyond any image
_CELL_OFFSET = float(1 << (_AXIS_TABLE_BITS - 1))  # added to cell coordinates so they are >= 0
_HEIGHTMAP_STEP_M = 2.5e-4  # surface height map resolution (m)
_NEAR_MARGIN_M = 0.01  # poses whose image misses the phantom's box by more than this are black
_MAX_STRETCH = 4.0  # cap on the tissue compression ratio (face pressed to 1/4 of the height)
_LOG_SPECKLE_BIAS_DB = 10.0 * 0.5772156649 / math.log(10.0)  # 2.507 dB
_SHAPE_CODES = {"ellipsoid": 0, "box": 1, "cylinder_x": 2, "cylinder_y": 3}


def check_pose(T_phantom_probe) -> np.ndarray:
    """Validate a probe pose and return it as a float64 (4, 4) array.

    `T_phantom_probe`: 4x4 homogeneous transform of the probe frame in the phantom frame
    (rotation block orthonormal, right-handed; translation in metres; last row 0 0 0 1).
    Raises ValueError on a wrong shape, non-finite entries or a rotation that is not one.
    """
    T = np.asarray(T_phantom_probe, dtype=np.float64)
    if T.shape != (4, 4):
        raise ValueError(f"T_phantom_probe must be a 4x4 homogeneous matrix, got shape {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"T_phantom_probe must be finite, got non-finite entries:\n{T}")
    R = T[:3, :3]
    if (
        np.max(np.abs(R.T @ R - np.eye(3))) > 1e-4
        or np.linalg.det(R) <= 0
        or np.max(np.abs(T[3] - (0.0, 0.0, 0.0, 1.0))) > 1e-9
    ):
        raise ValueError(
            "T_phantom_probe must be a rigid transform (orthonormal right-handed rotation, "
            f"last row 0 0 0 1), got:\n{T}"
        )
    return T


def pose_matrix(position, rotation) -> np.ndarray:
    """4x4 homogeneous transform from a position (3,) in metres and a 3x3 rotation matrix.

    Both are of the probe frame expressed in the phantom frame; the result is validated.
    """
    p = np.asarray(position, dtype=np.float64)
    R = np.asarray(rotation, dtype=np.float64)
    if p.shape != (3,) or R.shape != (3, 3):
        raise ValueError(f"position must have shape (3,) and rotation (3, 3), got {p.shape} and {R.shape}")
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return check_pose(T)


def probe_pose_on_surface(
    phantom: PhantomSpec | str, x: float, y: float, *, yaw: float = 0.0, indent_m: float = 0.0
) -> np.ndarray:
    """Pose (4x4, phantom frame) of a vertical probe resting on the surface above (x, y).

    x, y: metres, phantom frame. yaw: rotation (rad) of the lateral axis about the phantom z
    axis (0: lateral along phantom x). indent_m: how far (m, >= 0) the face is pressed below
    the undeformed surface. Raises ValueError if (x, y) is off the footprint.
    """
    spec = get_phantom(phantom)
    if not all(math.isfinite(v) for v in (x, y, yaw, indent_m)) or indent_m < 0:
        raise ValueError(f"x, y, yaw must be finite and indent_m >= 0, got {(x, y, yaw, indent_m)}")
    z = float(spec.surface_height(x, y))
    if not math.isfinite(z):
        raise ValueError(f"(x, y) = ({x}, {y}) m lies off the footprint of phantom {spec.name!r}")
    c, s = math.cos(yaw), math.sin(yaw)
    return pose_matrix((x, y, z - indent_m), ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))


def target_pose(phantom: PhantomSpec | str, *, yaw: float = 0.0, indent_m: float = 0.0) -> np.ndarray:
    """The template view: probe vertical on the surface above the target centre, lateral axis
    along phantom x (rotated by `yaw` rad about z), face pressed `indent_m` (m) below the
    undeformed surface, so the image plane cuts the target centre."""
    spec = get_phantom(phantom)
    c = spec.target_center
    return probe_pose_on_surface(spec, float(c[0]), float(c[1]), yaw=yaw, indent_m=indent_m)


def _gaussian_band(n: int, pitch: float, sigma: float) -> np.ndarray:
    """(n, n) symmetric matrix of Gaussian taps exp(-d^2 / 2 sigma^2), d = (i - k) * pitch,
    cut at 4 sigma, each row scaled to unit L2 norm (so white noise keeps unit power)."""
    d = (np.arange(n)[:, None] - np.arange(n)[None, :]) * pitch
    m = np.exp(-0.5 * (d / sigma) ** 2)
    m[np.abs(d) > 4 * sigma] = 0.0
    return m / np.linalg.norm(m, axis=1, keepdims=True)


def _shared_cell_gain(taps: np.ndarray, pitch: float, cell: float) -> float:
    """Power gain of a unit-L2 kernel applied to samples `pitch` apart that take their values
    from cells of size `cell` (samples k, l share a value with probability 1 - |k - l| pitch /
    cell over a random grid phase): sum_kl h_k h_l rho(k - l) >= 1."""
    lag = np.abs(np.arange(taps.size)[:, None] - np.arange(taps.size)[None, :]) * pitch
    return float(taps @ np.clip(1.0 - lag / cell, 0.0, 1.0) @ taps)


class UltrasoundSimulator:
    """B-mode images of one phantom for probe poses given in the phantom frame.

    Precomputes everything that does not depend on the pose (PSF matrices, tissue tables,
    surface height map, speckle tables, buffers); :meth:`image` then costs well under a
    millisecond at 128x128 on one core. Not thread-safe (it reuses its buffers).

    >>> sim = UltrasoundSimulator("phantom1")
    >>> img = sim.image(target_pose("phantom1"), np.ones(16, bool), 8.0)
    >>> img.shape, img.dtype.name, int(sim.image(target_pose("phantom1"), np.zeros(16), 8.0).max())
    ((128, 128), 'uint8', 0)
    """

    def __init__(self, phantom: PhantomSpec | str, config: UltrasoundConfig | None = None, *, seed: int = 0):
        """phantom: a spec or a name in PHANTOMS; config: defaults if None; seed: the speckle
        (scatterer) field, an int >= 0 -- the same seed and pose always give the same image."""
        if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        self.phantom = get_phantom(phantom)
        self.config = config if config is not None else UltrasoundConfig()
        self.seed = int(seed)
        cfg = self.config
        H, W = cfg.image_shape
        dz, dx = cfg.pixel_spacing_m
        cell = cfg.scatterer_cell_mm * 1e-3
        self._cell = cell
        # pixel centres in cell units: lateral (probe x) and depth (probe -z)
        self._u = ((np.arange(W) + 0.5) * dx - cfg.width_m / 2) / cell
        self._d = (np.arange(H) + 0.5) * dz / cell
        self._dx_c, self._dz_c = dx / cell, dz / cell
        self._image_hw = np.array([H, W])
        self._u32 = self._u.astype(np.float32)
        self._stretch: np.ndarray | None = None  # per-scanline tissue compression of the last frame
        self._pixel_basis = np.stack(
            [np.ones((H, W)), np.broadcast_to(self._u, (H, W)), np.broadcast_to(self._d[:, None], (H, W))]
        ).reshape(3, -1).astype(np.float32)
        # image rectangle corners (u, d) in cell units, for the "near the phantom" test
        self._rect = np.array([(u, d) for u in (self._u[0], self._u[-1]) for d in (self._d[0], self._d[-1])])
        sx, sy, sz = self.phantom.size
        m = _NEAR_MARGIN_M
        self._near_lo = np.array([-sx / 2 - m, -sy / 2 - m, -m]) / cell
        self._near_hi = np.array([sx / 2 + m, sy / 2 + m, sz + m]) / cell
        rng = np.random.default_rng(self.seed)
        self._init_tissue_tables()
        self._init_heightmap()
        self._init_regions()
        # PSF: G = F @ lateral (along columns), then axial @ G (along depth); real, on Re and Im
        self._axial = _gaussian_band(H, dz, cfg.axial_psf_mm * 1e-3).astype(np.float32)
        self._lateral = _gaussian_band(W, dx, cfg.lateral_psf_mm * 1e-3).T.astype(np.float32).copy()
        # neighbouring pixels in one scatterer cell add coherently: scale the amplitudes so that
        # background speckle keeps unit mean power (calibrated for an axis-aligned probe)
        speckle_gain = _shared_cell_gain(self._axial[H // 2], dz, cell) * _shared_cell_gain(
            self._lateral[:, W // 2], dx, cell
        )
        self._init_scatterers(rng, 1.0 / math.sqrt(speckle_gain))
        # a flat boundary normal to the beam peaks at |r| * axial peak * lateral sum
        line_peak = float(self._axial[H // 2, H // 2] * self._lateral[:, W // 2].sum())
        self._bnd_table = (cfg.boundary_gain / line_peak * self._r_table).astype(np.float32)
        # display: gray = 10 log10(power) * k + row offset (TGC, gain) + column offset (coupling)
        self._db_to_gray = 255.0 / cfg.dynamic_range_db
        depth_cm = self._d * cell * 100.0
        self._row_gray = (
            (cfg.tgc_db_per_cm * depth_cm + cfg.gain_db + cfg.dynamic_range_db) * self._db_to_gray
        ).astype(np.float32)[:, None]
        self._coupling_cache: dict[int, np.ndarray] = {}
        sigma_cols = cfg.coupling_blur_mm * 1e-3 / dx
        cols = np.arange(W)
        blur = np.exp(-0.5 * ((cols[:, None] - cols[None, :]) / max(sigma_cols, 1e-6)) ** 2)
        self._coupling_blur = blur / blur.sum(axis=1, keepdims=True)  # (W, W), rows sum to 1
        self._gap_rows = max(1, int(math.ceil(cfg.max_gap_mm * 1e-3 / dz)))
        # per-frame buffers
        self._pts = np.empty((3, H, W), dtype=np.float32)  # positions, cell units + _CELL_OFFSET
        self._cells = np.empty((3, H, W), dtype=np.intp)  # integer cells (same units)
        self._idx = np.empty((2, H, W), dtype=np.intp)
        self._labels_ext = np.full((H + 1, W), LABEL_OUTSIDE, dtype=np.intp)  # row 0: gel above
        self._pairs = np.empty((H, W), dtype=np.intp)
        self._inside = np.empty((H, W), dtype=bool)
        self._field = np.empty((2, H, W), dtype=np.float32)
        self._blurred = np.empty((2, H, W), dtype=np.float32)
        self._f32 = np.empty((3, H, W), dtype=np.float32)
        self._log_trans = np.zeros((H + 1, W), dtype=np.float32)  # row 0 stays 0

    # ------------------------------------------------------------------ precomputation
    def _init_tissue_tables(self) -> None:
        """Per-label echogenicity and per-(label above, label) transmission and reflection."""
        cfg, spec = self.config, self.phantom
        ac = cfg.acoustics
        media = [ac["outside"], ac["table"], ac["background"]] + [ac[r.kind] for r in spec.regions]
        echo = [m.echogenicity for m in media]
        for k, region in enumerate(spec.regions):
            if region.echogenicity is not None:
                echo[FIRST_REGION_LABEL + k] = region.echogenicity
        z = np.array([m.impedance_mrayl for m in media])
        # two-way amplitude loss per depth sample, in nepers
        dz_cm = cfg.pixel_spacing_m[0] * 100.0
        att = np.array([m.attenuation_db_cm_mhz for m in media]) * (-2.0 * cfg.center_frequency_mhz * dz_cm)
        att *= math.log(10.0) / 20.0
        r = np.abs(z[None, :] - z[:, None]) / (z[None, :] + z[:, None])  # [label above, label]
        self._n_labels = len(media)
        self._echo_table = np.asarray(echo, dtype=np.float32)
        self._r_table = r.reshape(-1)
        self._inc_table = (att[None, :] + np.log1p(-(r**2))).reshape(-1).astype(np.float32)

    def _axis_cells(self) -> np.ndarray:
        """Cell index (phantom frame, no offset) of each entry of a per-axis table."""
        return np.arange(1 << _AXIS_TABLE_BITS) - int(_CELL_OFFSET)

    def _init_heightmap(self) -> None:
        """Surface height map over the footprint (a -inf border around it) and per-axis tables
        mapping an integer cell to its flat height-map index, so a lookup is two takes."""
        sx, sy, _ = self.phantom.size
        nx, ny = (int(math.ceil(s / _HEIGHTMAP_STEP_M)) + 1 for s in (sx, sy))
        gx = np.linspace(-sx / 2, sx / 2, nx)
        gy = np.linspace(-sy / 2, sy / 2, ny)
        hm = np.full((nx + 2, ny + 2), -np.inf)
        hm[1:-1, 1:-1] = self.phantom.surface_height(gx[:, None], gy[None, :]) / self._cell + _CELL_OFFSET
        self._hm = hm.astype(np.float32).reshape(-1)
        centre = (self._axis_cells() + 0.5) * self._cell  # cell centres (m)
        node_x = np.clip(np.rint((centre + sx / 2) * (nx - 1) / sx) + 1, 0, nx + 1)
        node_y = np.clip(np.rint((centre + sy / 2) * (ny - 1) / sy) + 1, 0, ny + 1)
        self._hm_x = (node_x * (ny + 2)).astype(np.intp)
        self._hm_y = node_y.astype(np.intp)

    def _init_regions(self) -> None:
        """Region centres, half extents (cell units) and shape codes."""
        regions = self.phantom.regions
        self._reg_center = np.array([r.center for r in regions]).reshape(-1, 3) / self._cell
        self._reg_half = np.array([r.half_extents for r in regions]).reshape(-1, 3) / self._cell
        self._reg_inv_half = 1.0 / self._reg_half
        self._reg_shape = [_SHAPE_CODES[r.shape] for r in regions]
        self._reg_center_off = (self._reg_center + _CELL_OFFSET).astype(np.float32)[:, :, None, None]
        self._reg_inv_half32 = self._reg_inv_half.astype(np.float32)[:, :, None, None]

    def _init_scatterers(self, rng: np.random.Generator, scale: float) -> None:
        """Seeded per-axis hash tables and the complex amplitude table (E|s|^2 = scale^2)."""
        n = 1 << _SCATTER_TABLE_BITS
        self._hash_tables = rng.integers(0, n, size=(3, 1 << _AXIS_TABLE_BITS)).astype(np.intp)
        scatter = rng.standard_normal((2, n)) * (scale / math.sqrt(2.0))
        self._scatter_re, self._scatter_im = scatter.astype(np.float32)

    def _coupling_matrix(self, n: int) -> np.ndarray:
        """(W, n) matrix: n contact values (rays from the −x to the +x edge) -> per-scanline
        coupling, linearly interpolated and smoothed laterally by `coupling_blur_mm`."""
        m = self._coupling_cache.get(n)
        if m is None:
            W = self.config.image_shape[1]
            x_cols = (np.arange(W) + 0.5) / W  # column centres as a fraction of the face
            interp = np.array([np.interp(x_cols, np.linspace(0, 1, n), row) for row in np.eye(n)]).T
            m = self._coupling_cache[n] = self._coupling_blur @ interp
        return m

    # ------------------------------------------------------------------ coupling
    def _check_coupling(self, contact, normal_force) -> np.ndarray:
        c = np.asarray(contact, dtype=np.float64)
        if c.ndim != 1 or c.size < 2:
            raise ValueError(
                f"contact must be a 1-D array of n >= 2 values (rays across the face), got shape {c.shape}"
            )
        if not np.all(np.isfinite(c)) or c.min() < 0.0 or c.max() > 1.0:
            raise ValueError(f"contact values must be bool or floats in [0, 1], got {contact!r}")
        if not (
            isinstance(normal_force, (int, float, np.number))
            and math.isfinite(normal_force)
            and normal_force >= 0
        ):
            raise ValueError(f"normal_force must be a finite force >= 0 N, got {normal_force!r}")
        return c

    def coupled(self, contact, normal_force: float, *, validate: bool = True) -> bool:
        """Whether a US image exists: at least `min_coupled_fraction` of the face touches (mean of
        `contact`, (n,) bool or [0, 1] per ray from the −x to the +x edge of the face) and the
        normal force (N) exceeds `coupling_min_force_n`. `validate=False` skips the input
        checks (for a caller's own float64 contact array and finite force, e.g. the env)."""
        c = self._check_coupling(contact, normal_force) if validate else contact
        frac = float(c.mean())
        cfg = self.config
        return frac > 0.0 and frac >= cfg.min_coupled_fraction and cfg.force_factor(normal_force) > 0

    def coupling_profile(self, contact, normal_force: float, *, validate: bool = True) -> np.ndarray:
        """Echo amplitude factor per scanline (W,) in [0, 1] from the contact rays and the force."""
        c = self._check_coupling(contact, normal_force) if validate else contact
        return self._coupling_matrix(c.size) @ c * self.config.force_factor(normal_force)

    # ------------------------------------------------------------------ imaging
    def image(
        self,
        T_phantom_probe,
        contact,
        normal_force: float,
        out: np.ndarray | None = None,
        *,
        speckle: bool = True,
        validate: bool = True,
    ) -> np.ndarray:
        """B-mode image (H, W) uint8 for a probe pose, contact state and normal force.

        T_phantom_probe: 4x4 pose of the probe frame in the phantom frame (metres).
        contact: (n,) bool or float in [0, 1], n >= 2: coupling of rays across the face, from the
        −x edge to the +x edge (both included); interpolated to the W scanlines.
        normal_force: probe force along its axis in newtons (>= 0).
        out: optional (H, W) uint8 array to write into (returned).
        speckle: False renders the speckle-free expected image (log of the mean power, less the
        2.5 dB by which the mean of log-speckle lies below it): a structural template.
        validate: False skips the checks of the pose, contact and force (for a caller that
        builds them itself: a rigid float64 (4, 4) pose, a float64 (n,) contact array in
        [0, 1], a finite force >= 0; e.g. the env, every step); `out` is checked either way.
        Rows are depth (row 0 at the face), columns lateral (column 0 at probe −x).
        """
        T = check_pose(T_phantom_probe) if validate else T_phantom_probe
        col_amp = self.coupling_profile(contact, normal_force, validate=validate)
        H, W = self.config.image_shape
        if out is None:
            out = np.empty((H, W), dtype=np.uint8)
        elif out.shape != (H, W) or out.dtype != np.uint8:
            raise ValueError(f"out must be a uint8 array of shape {(H, W)}, got {out.dtype} {out.shape}")
        if col_amp.max() <= 1e-6 or not self._near(T):
            out[...] = 0
            return out
        power = self._envelope_power(T, speckle)
        # scanlines that do not reach the skin within max_gap_mm are not coupled
        reach = (self._labels_ext[1 : 1 + self._gap_rows] != LABEL_OUTSIDE).any(axis=0)
        col_amp = col_amp * (self._coupling_blur @ reach)
        np.log10(power, out=power)
        power *= 10.0 * self._db_to_gray
        power += self._row_gray
        if not speckle:  # E[10 log10 P] = 10 log10 E[P] - 10 gamma / ln 10 for exponential P
            power -= np.float32(_LOG_SPECKLE_BIAS_DB * self._db_to_gray)
        power += (20.0 * self._db_to_gray) * np.log10(np.maximum(col_amp, 1e-12)).astype(np.float32)
        np.clip(power, 0.0, 255.0, out=power)
        np.copyto(out, power, casting="unsafe")
        return out

    def labels(self, T_phantom_probe) -> np.ndarray:
        """Tissue label per pixel (H, W) for a pose: 0 outside, 1 table, 2 background, 3 + k for
        region k of the phantom (later regions drawn over earlier ones). A copy."""
        T = check_pose(T_phantom_probe)
        if not self._near(T):
            return np.full(self.config.image_shape, LABEL_OUTSIDE, dtype=np.intp)
        self._sample_points(T)
        return self._label_samples(T).copy()

    def _near(self, T: np.ndarray) -> bool:
        """Whether the image rectangle's bounding box meets the phantom's box (plus a margin)."""
        corners = T[:3, 3] / self._cell + self._rect @ np.stack([T[:3, 0], -T[:3, 2]])
        return bool(np.all(corners.max(0) >= self._near_lo) and np.all(corners.min(0) <= self._near_hi))

    def _sample_points(self, T: np.ndarray) -> None:
        """Fill the position (cell units + offset) and integer cell of every pixel centre in the
        undeformed phantom, with each scanline's tissue column compressed (see _compression)."""
        basis = np.empty((3, 3), dtype=np.float32)  # pts = basis @ (1, u, d) per pixel
        basis[:, 0] = T[:3, 3] / self._cell + _CELL_OFFSET
        basis[:, 1] = T[:3, 0]
        basis[:, 2] = -T[:3, 2]
        pts = self._pts
        np.matmul(basis, self._pixel_basis, out=pts.reshape(3, -1))
        self._stretch = self._compression(basis)
        if self._stretch is not None:
            pts[2] -= _CELL_OFFSET
            pts[2] *= self._stretch
            pts[2] += _CELL_OFFSET
        np.copyto(self._cells, pts, casting="unsafe")  # >= 0, so truncation is floor

    def _compression(self, basis: np.ndarray) -> np.ndarray | None:
        """Per-scanline vertical stretch (W,) mapping the pressed tissue back to the undeformed
        phantom, or None if the face is nowhere below the surface.

        Soft-tissue model: where the face point of a scanline lies at height z_f below the
        surface height s above it (phantom frame), the column between the table (z = 0) and
        the face is the undeformed column [0, s] compressed uniformly, so a sample at height z
        shows the tissue at z * s / z_f: pressing moves shallow structures little and the
        table fully, as in a real soft phantom (lateral bulging is ignored)."""
        face = basis[:, :1] + basis[:, 1:2] * self._u32  # (3, W) face points, cell units + offset
        cells = face[:2].astype(np.intp)
        surface = self._hm[self._hm_x.take(cells[0], mode="wrap") + self._hm_y.take(cells[1], mode="wrap")]
        z_face = face[2] - _CELL_OFFSET
        pressed = (surface - _CELL_OFFSET > z_face) & (z_face > 0)
        if not pressed.any():
            return None
        stretch = np.ones_like(z_face)
        stretch[pressed] = (surface[pressed] - _CELL_OFFSET) / z_face[pressed]
        return np.minimum(stretch, _MAX_STRETCH, out=stretch)

    def _label_samples(self, T: np.ndarray) -> np.ndarray:
        """Tissue labels of the sampled points (a view into a buffer)."""
        cells, flat = self._cells, self._pairs
        labels = self._labels_ext[1:]
        inside = self._inside
        height = self._f32[0]
        np.take(self._hm_x, cells[0], out=flat, mode="wrap")
        np.take(self._hm_y, cells[1], out=self._idx[0], mode="wrap")
        flat += self._idx[0]
        np.take(self._hm, flat, out=height, mode="clip")
        np.less_equal(self._pts[2], height, out=inside)
        np.multiply(inside, LABEL_BACKGROUND, out=labels)
        np.less(self._pts[2], _CELL_OFFSET, out=inside)
        np.copyto(labels, LABEL_TABLE, where=inside)
        if self._reg_shape:
            self._paint_regions(T, labels)
        return labels

    def _region_windows(self, T: np.ndarray) -> list[list[int]]:
        """Pixel windows [row0, row1, col0, col1) holding each region's cut by the image plane:
        its bounding box (compressed as the tissue is) projected on the depth and lateral axes
        (empty where the plane misses the box)."""
        R = T[:3, :3]
        centre, half = self._reg_center, self._reg_half
        if self._stretch is not None:  # the compressed heights of the box span z / stretch
            k_lo, k_hi = float(self._stretch.min()), float(self._stretch.max())
            z = np.stack([centre[:, 2] - half[:, 2], centre[:, 2] + half[:, 2]], 1)
            lo = np.minimum(z[:, 0] / k_lo, z[:, 0] / k_hi)
            hi = np.maximum(z[:, 1] / k_lo, z[:, 1] / k_hi)
            centre = np.column_stack([centre[:, :2], (lo + hi) / 2])
            half = np.column_stack([half[:, :2], (hi - lo) / 2])
        proj = (centre - T[:3, 3] / self._cell) @ R  # (u, elevation, -d) of each centre
        reach = half @ np.abs(R)  # half extent of each box along each probe axis
        # pixel coordinates (row, col) of the centres and half extents in pixels
        pix = np.stack([-proj[:, 2] / self._dz_c - 0.5, (proj[:, 0] - self._u[0]) / self._dx_c], 1)
        half_pix = reach[:, [2, 0]] / (self._dz_c, self._dx_c)
        lo = np.clip(np.floor(pix - half_pix), 0, self._image_hw)
        hi = np.clip(np.ceil(pix + half_pix) + 1, 0, self._image_hw)
        lo[np.abs(proj[:, 1]) > reach[:, 1]] = self._image_hw  # plane misses: empty window
        return np.concatenate([lo, hi], 1)[:, [0, 2, 1, 3]].astype(int).tolist()

    def _paint_regions(self, T: np.ndarray, labels: np.ndarray) -> None:
        """Overwrite `labels` with region labels where samples inside the phantom lie in a region."""
        for k, (r0, r1, c0, c1) in enumerate(self._region_windows(T)):
            if r0 >= r1 or c0 >= c1:
                continue
            sub_pts = self._pts[:, r0:r1, c0:c1]
            q = (sub_pts - self._reg_center_off[k]) * self._reg_inv_half32[k]  # region units
            shape = self._reg_shape[k]
            if shape == 0:  # ellipsoid
                mask = np.einsum("mij,mij->ij", q, q) <= 1.0
            elif shape == 1:  # box
                mask = np.abs(q).max(axis=0) <= 1.0
            else:  # elliptic cylinder along x (2) or y (3)
                axis, a, b = (0, 1, 2) if shape == 2 else (1, 0, 2)
                mask = (np.abs(q[axis]) <= 1.0) & (q[a] ** 2 + q[b] ** 2 <= 1.0)
            sub = labels[r0:r1, c0:c1]
            mask &= sub >= LABEL_BACKGROUND  # regions exist only inside the phantom
            np.copyto(sub, FIRST_REGION_LABEL + k, where=mask)

    def _scatterers(self) -> None:
        """Fill self._field with the tissue-fixed complex scatterer amplitudes of the samples
        (simple tabulation hashing of the integer cell into the amplitude table)."""
        cells, idx, tables = self._cells, self._idx, self._hash_tables
        np.take(tables[0], cells[0], out=idx[0], mode="wrap")
        np.take(tables[1], cells[1], out=idx[1], mode="wrap")
        np.bitwise_xor(idx[0], idx[1], out=idx[0])
        np.take(tables[2], cells[2], out=idx[1], mode="wrap")
        np.bitwise_xor(idx[0], idx[1], out=idx[0])
        np.take(self._scatter_re, idx[0], out=self._field[0], mode="clip")
        np.take(self._scatter_im, idx[0], out=self._field[1], mode="clip")

    def _envelope_power(self, T: np.ndarray, speckle: bool = True) -> np.ndarray:
        """Squared envelope (H, W) float32 after the PSF, relative to background tissue RMS
        (1.0 for echogenicity 1, full transmission); a view into a buffer. Without `speckle`,
        its expectation over scatterer fields: the diffuse power (echogenicity x transmission)^2
        blurred by the squared PSF plus the coherent specular echo."""
        self._sample_points(T)
        labels = self._label_samples(T)
        pairs = self._pairs
        np.multiply(self._labels_ext[:-1], self._n_labels, out=pairs)
        pairs += labels
        echo, trans, bnd = self._f32
        np.take(self._echo_table, labels, out=echo, mode="clip")
        # transmission seen by the echo of row i: the losses of rows 0..i-1 (log, exclusive sum)
        np.take(self._inc_table, pairs, out=trans, mode="clip")
        log_t = self._log_trans
        np.cumsum(trans, axis=0, out=log_t[1:])
        np.exp(log_t[:-1], out=trans)
        np.take(self._bnd_table, pairs, out=bnd, mode="clip")
        field = self._field
        power = self._f32[0]
        if not speckle:
            diffuse = (echo * trans) ** 2
            coherent = self._axial @ (bnd * trans @ self._lateral)
            np.matmul(self._axial**2, diffuse @ self._lateral**2, out=power)
            power += coherent**2
            return np.maximum(power, 1e-30, out=power)
        self._scatterers()
        field *= echo
        field[0] += bnd
        field *= trans
        np.matmul(field, self._lateral, out=self._blurred)
        np.matmul(self._axial, self._blurred, out=field)
        np.multiply(field[0], field[0], out=power)
        np.multiply(field[1], field[1], out=self._f32[1])
        power += self._f32[1]
        return np.maximum(power, 1e-30, out=power)
