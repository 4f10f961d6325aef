"""Settings of the B-mode simulator: probe geometry, pulse, display and coupling.

All lengths of the image are in the probe frame (see :mod:`sonobot.ultrasound.simulator`):
lateral = probe x (the array direction), depth = −z (into the tissue).

>>> cfg = UltrasoundConfig()
>>> cfg.image_shape, round(cfg.pixel_spacing_m[0] * 1000, 4)
((128, 128), 0.4688)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

TISSUE_CLASSES: tuple[str, ...] = ("outside", "table", "background", "lesion", "inclusion", "bone", "vessel")
"""Names the acoustic table must hold: the phantom's region kinds plus the three media that
are not regions ("outside": air above the surface and the couplant gel; "table": the support
under the phantom, z < 0; "background": the phantom's bulk material)."""


def _check_range(owner: str, name: str, value: float, lo: float, hi: float) -> None:
    """Raise ValueError unless `lo <= value <= hi` (and finite)."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"{owner}.{name} must be in [{lo}, {hi}], got {value!r}")


@dataclass(frozen=True)
class TissueAcoustics:
    """Acoustic properties of one tissue class."""

    echogenicity: float
    """Mean amplitude of the diffuse (speckle) echo relative to background tissue (1.0);
    a region's own `TissueRegion.echogenicity` overrides it."""
    impedance_mrayl: float
    """Acoustic impedance Z in MRayl (10^6 kg m^-2 s^-1). The pressure reflection coefficient
    at a boundary is r = (Z2 - Z1) / (Z2 + Z1): it sets the specular echo and, by 1 - r^2,
    the energy lost to everything below."""
    attenuation_db_cm_mhz: float
    """Attenuation in dB per cm per MHz (one way); the echo loses twice this per cm of depth."""

    def __post_init__(self) -> None:
        _check_range("TissueAcoustics", "echogenicity", self.echogenicity, 0.0, 10.0)
        _check_range("TissueAcoustics", "impedance_mrayl", self.impedance_mrayl, 1e-4, 100.0)
        _check_range("TissueAcoustics", "attenuation_db_cm_mhz", self.attenuation_db_cm_mhz, 0.0, 100.0)


DEFAULT_ACOUSTICS: dict[str, TissueAcoustics] = {
    # Couplant gel / air gap above the skin: no echo and no loss (the probe's coupling is
    # modelled apart, from the contact state); Z of gel, so entering the skin costs nothing.
    "outside": TissueAcoustics(0.0, 1.50, 0.0),
    # Acrylic table under the phantom: a bright line at the bottom, nothing below it.
    "table": TissueAcoustics(0.0, 3.2, 30.0),
    # Gelatin/agar phantom bulk, close to soft tissue.
    "background": TissueAcoustics(1.0, 1.54, 0.5),
    # Echogenicities of the region kinds as documented in sonobot.sim.phantoms.TissueRegion.
    "lesion": TissueAcoustics(0.35, 1.58, 0.5),
    "inclusion": TissueAcoustics(1.8, 1.65, 0.7),
    # Cortical bone: r ~ 0.67 against tissue (bright rim) and ~20 dB/cm/MHz (full shadow).
    "bone": TissueAcoustics(0.1, 7.8, 20.0),
    # Blood: anechoic, attenuates less than tissue (slight posterior enhancement).
    "vessel": TissueAcoustics(0.02, 1.61, 0.15),
}
"""Literature values (Szabo, *Diagnostic Ultrasound Imaging*, 2nd ed., tables 4.1 and B.1)."""


def _default_acoustics() -> dict[str, TissueAcoustics]:
    return dict(DEFAULT_ACOUSTICS)


@dataclass(frozen=True)
class UltrasoundConfig:
    """Linear-array B-mode simulator settings (image geometry, pulse, display, coupling)."""

    width_m: float = 0.04
    """Lateral field of view in metres = the probe's aperture (probe x axis), centred on the
    probe face centre. Range [0.005, 0.2]."""
    depth_m: float = 0.06
    """Imaging depth in metres from the probe face along −z of the probe frame. Range [0.005, 0.3]."""
    image_shape: tuple[int, int] = (128, 128)
    """Output size (rows = depth samples, columns = scanlines), each in [16, 1024]."""
    center_frequency_mhz: float = 5.0
    """Transmit centre frequency in MHz (scales attenuation). Range [1, 20]."""
    axial_psf_mm: float = 0.3
    """Standard deviation (mm) of the pulse envelope along depth: the axial PSF is the Gabor pulse
    exp(-z^2 / 2 s^2) cos(2 pi f z / c) at baseband, i.e. its Gaussian envelope. Range [0.05, 5]."""
    lateral_psf_mm: float = 0.5
    """Standard deviation (mm) of the Gaussian lateral beam profile. Range [0.05, 10]."""
    scatterer_cell_mm: float = 0.5
    """Edge (mm) of the cubic cells of the tissue-fixed random scatterer field; each cell holds one
    complex Gaussian scatterer amplitude. Coarser than a pixel (0.31 x 0.47 mm by default), so a
    sub-pixel probe motion shifts the speckle with the tissue instead of drawing new scatterers
    for every pixel (a finer grid makes MI jitter by ~0.1 of its value from one 0.25 mm step to
    the next); together with the PSF it sets the speckle grain (~1 x 0.7 mm). Range [0.02, 2]."""
    tgc_db_per_cm: float = 4.5
    """Time-gain compensation in dB per cm of depth (the background's two-way loss at 5 MHz is
    5 dB/cm: a slight darkening with depth is left, as on a real scanner). Range [0, 40]."""
    dynamic_range_db: float = 60.0
    """Displayed dynamic range in dB: echoes this far below white are black. Range [10, 120]."""
    gain_db: float = -24.0
    """Fixed, calibrated display gain in dB: an echo of background tissue at its RMS level (full
    transmission, full coupling, after TGC) is shown `gain_db` below white. Not adapted per frame,
    so a frame without coupling is black. Range [-120, 20]."""
    boundary_gain: float = 15.0
    """Peak envelope of a flat boundary normal to the beam per unit pressure-reflection coefficient
    |r|, relative to the RMS speckle echo of background tissue (bone, |r| = 0.67: about +20 dB).
    Range [0, 1000]."""
    coupling_min_force_n: float = 0.3
    """Normal probe force (N) below which nothing couples (no image). Range [0, 50]."""
    coupling_full_force_n: float = 3.0
    """Normal probe force (N) at which coupling saturates; between the two forces the echo
    amplitude rises linearly from 0 to 1. Must exceed `coupling_min_force_n`. Range [0.01, 100]."""
    coupling_blur_mm: float = 1.5
    """Standard deviation (mm) of the lateral smoothing of the per-scanline coupling mask, so a
    partly lifted face gives soft dark columns. Range [0, 20]."""
    max_gap_mm: float = 2.0
    """Thickest air gap (mm) between the face and the skin that couplant still bridges: a scanline
    whose first `max_gap_mm` lie wholly outside the phantom carries no echo, whatever the contact
    input says (a hovering or overhanging probe images nothing). Range [0, 50]."""
    min_coupled_fraction: float = 0.5
    """Fraction of the face (mean of the contact values) that must touch for an image to exist
    (:meth:`UltrasoundSimulator.coupled`). Range [0, 1]."""
    contact_rays: int = 16
    """How many contact rays the simulator should cast across the face (evenly from the −x edge to
    the +x edge, both included); any n >= 2 is accepted. Range [2, 1024]."""
    acoustics: dict[str, TissueAcoustics] = field(default_factory=_default_acoustics)
    """Acoustic properties per tissue class; must hold every name in :data:`TISSUE_CLASSES`."""

    def __post_init__(self) -> None:
        owner = "UltrasoundConfig"
        _check_range(owner, "width_m", self.width_m, 0.005, 0.2)
        _check_range(owner, "depth_m", self.depth_m, 0.005, 0.3)
        shape = tuple(self.image_shape)
        if len(shape) != 2 or not all(isinstance(n, int) and 16 <= n <= 1024 for n in shape):
            raise ValueError(f"{owner}.image_shape must be two integers in [16, 1024], got {self.image_shape!r}")
        object.__setattr__(self, "image_shape", shape)
        _check_range(owner, "center_frequency_mhz", self.center_frequency_mhz, 1.0, 20.0)
        _check_range(owner, "axial_psf_mm", self.axial_psf_mm, 0.05, 5.0)
        _check_range(owner, "lateral_psf_mm", self.lateral_psf_mm, 0.05, 10.0)
        _check_range(owner, "scatterer_cell_mm", self.scatterer_cell_mm, 0.02, 2.0)
        _check_range(owner, "tgc_db_per_cm", self.tgc_db_per_cm, 0.0, 40.0)
        _check_range(owner, "dynamic_range_db", self.dynamic_range_db, 10.0, 120.0)
        _check_range(owner, "gain_db", self.gain_db, -120.0, 20.0)
        _check_range(owner, "boundary_gain", self.boundary_gain, 0.0, 1000.0)
        _check_range(owner, "coupling_min_force_n", self.coupling_min_force_n, 0.0, 50.0)
        _check_range(owner, "coupling_full_force_n", self.coupling_full_force_n, 0.01, 100.0)
        if self.coupling_full_force_n <= self.coupling_min_force_n:
            raise ValueError(
                f"{owner}.coupling_full_force_n must exceed coupling_min_force_n "
                f"({self.coupling_min_force_n}), got {self.coupling_full_force_n!r}"
            )
        _check_range(owner, "coupling_blur_mm", self.coupling_blur_mm, 0.0, 20.0)
        _check_range(owner, "max_gap_mm", self.max_gap_mm, 0.0, 50.0)
        _check_range(owner, "min_coupled_fraction", self.min_coupled_fraction, 0.0, 1.0)
        if not (isinstance(self.contact_rays, int) and 2 <= self.contact_rays <= 1024):
            raise ValueError(f"{owner}.contact_rays must be an integer in [2, 1024], got {self.contact_rays!r}")
        missing = [k for k in TISSUE_CLASSES if k not in self.acoustics]
        if missing or not all(isinstance(v, TissueAcoustics) for v in self.acoustics.values()):
            raise ValueError(
                f"{owner}.acoustics must map each of {TISSUE_CLASSES} to a TissueAcoustics; missing {missing}"
            )

    @property
    def pixel_spacing_m(self) -> tuple[float, float]:
        """(depth, lateral) distance between pixel centres in metres."""
        rows, cols = self.image_shape
        return self.depth_m / rows, self.width_m / cols

    def force_factor(self, normal_force: float) -> float:
        """Echo amplitude factor in [0, 1] from the probe's normal force (N): 0 below
        `coupling_min_force_n`, 1 from `coupling_full_force_n` on, linear between."""
        lo, hi = self.coupling_min_force_n, self.coupling_full_force_n
        return min(max((normal_force - lo) / (hi - lo), 0.0), 1.0)
