"""Mutual information between a B-mode image and a template (the paper's Eq. 8).

MI = sum_{a,b} p(a, b) log(p(a, b) / (p(a) p(b))) in nats, from the joint histogram of the
two images' gray levels, each quantized into `bins` equal bins over the fixed range [0, 256)
(uint8 gray levels; no per-image range, so a black image has zero entropy and MI = 0).
The normalized variant is the symmetric uncertainty 2 MI / (H(image) + H(template)) in [0, 1];
:meth:`TemplateMatcher.relative` scales MI by the template's MI with itself (1 at the template
pose, 0 for a black frame), a reward scale that is comparable across phantoms.

The reward (:class:`TemplateMatcher`) does not take MI of the raw images. On raw speckle MI is
a needle (the speckle only matches itself within a fraction of a millimetre), and block means
of 4x4 or 8x8 pixels are not enough either: the lesions are 16-20 mm wide, and once the lesion
no longer overlaps its template position (about 10 mm off) MI sits on a noisy floor. The
matcher therefore

1. smooths both images with an anisotropic Gaussian, narrow along depth (sigma 2 px = 0.9 mm at
   the default 128 x 128 over 60 mm: the depth of a structure is sharp information) and wide
   laterally (sigma 36 px = 11 mm over 40 mm), sampled every 4 rows and 8 columns (32 x 16);
2. fills the joint histogram by partial-volume interpolation (each sample splits its weight
   linearly between the two nearest bin centres of each image, Maes et al. 1997), so MI does
   not jump when a smooth region drifts across a bin edge; 32 bins over [0, 256).

With these choices MI falls monotonically over 0-20 mm of lateral offset (2.5 mm steps) on
phantoms 1-3, both directions, for each of the 8 speckle seeds tried, instead of flattening
after ~10 mm.

Force: pressing harder compresses the tissue and moves the table line at the bottom of the
image, so on target 4-12 N instead of the template's 8 N gives about 0.6-0.95 of the template
MI, while at any one force the target still scores above 5 mm off. Build the template at the
force the controller holds and with the phantom's actual stiffness
(:func:`sonobot.ultrasound.templates.template` takes both).

>>> import numpy as np
>>> t = np.repeat(np.arange(0, 256, 2, dtype=np.uint8)[:, None], 128, 1)  # gray ramp in depth
>>> m = TemplateMatcher(t)
>>> m.similarity(t) > 2.0, round(m.relative(t), 3), m.similarity(np.zeros_like(t))
(True, 1.0, 0.0)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

BINS_RANGE = (2, 256)
"""Accepted numbers of histogram bins (16-32 is the useful range for a 32 x 32 to 128 x 128 image)."""


def _check_bins(bins: int) -> int:
    lo, hi = BINS_RANGE
    if not (isinstance(bins, (int, np.integer)) and lo <= bins <= hi):
        raise ValueError(f"bins must be an integer in [{lo}, {hi}], got {bins!r}")
    return int(bins)


def quantize(image: np.ndarray, bins: int) -> np.ndarray:
    """Bin index (intp, same shape) of each gray level in [0, 256): floor(v * bins / 256),
    values outside [0, 256) clipped into the first or last bin."""
    bins = _check_bins(bins)
    q = np.asarray(image, dtype=np.float32) * np.float32(bins / 256.0)
    np.clip(q, 0, bins - 1, out=q)
    return q.astype(np.intp)


def _entropy_of_counts(counts: np.ndarray, n: int) -> float:
    """Shannon entropy (nats) of a histogram with `n` samples in total."""
    c = counts[counts > 0].astype(np.float64)
    return float(math.log(n) - (c * np.log(c)).sum() / n)


def _mi(h_image: float, h_template: float, h_joint: float) -> float:
    """MI = H(image) + H(template) - H(joint), with rounding residue (< 1e-9 nats) set to 0."""
    mi = h_image + h_template - h_joint
    return mi if mi > 1e-9 else 0.0


def _entropies(image_q: np.ndarray, template_q: np.ndarray, bins: int) -> tuple[float, float, float]:
    """(H(image), H(template), H(joint)) in nats from two equally shaped bin-index arrays."""
    if image_q.shape != template_q.shape:
        raise ValueError(f"image and template must have the same shape, got {image_q.shape} and {template_q.shape}")
    n = image_q.size
    joint = np.bincount((template_q * bins + image_q).ravel(), minlength=bins * bins).reshape(bins, bins)
    return (
        _entropy_of_counts(joint.sum(axis=0), n),
        _entropy_of_counts(joint.sum(axis=1), n),
        _entropy_of_counts(joint, n),
    )


def mutual_information(image: np.ndarray, template_q: np.ndarray, bins: int = 24) -> float:
    """MI (nats) of Eq. 8 between a gray image (values in [0, 256), e.g. uint8) and a template
    already quantized by :func:`quantize` with the same `bins`; both of one shape."""
    bins = _check_bins(bins)
    h_i, h_t, h_j = _entropies(quantize(image, bins), np.asarray(template_q), bins)
    return _mi(h_i, h_t, h_j)


def normalized_mutual_information(image: np.ndarray, template_q: np.ndarray, bins: int = 24) -> float:
    """Symmetric uncertainty 2 MI / (H(image) + H(template)) in [0, 1] (0 if both are flat)."""
    bins = _check_bins(bins)
    h_i, h_t, h_j = _entropies(quantize(image, bins), np.asarray(template_q), bins)
    return 2.0 * _mi(h_i, h_t, h_j) / (h_i + h_t) if h_i + h_t > 0 else 0.0


def _smoothing_matrix(n: int, sigma: float, stride: int) -> np.ndarray:
    """(ceil(n / stride), n) float32 matrix: Gaussian-weighted means (std `sigma` samples, cut
    at the borders and renormalized) centred on every `stride`-th block of samples."""
    centres = np.arange(0, n, stride) + (min(stride, n) - 1) / 2.0
    if sigma > 0:
        m = np.exp(-0.5 * ((np.arange(n)[None, :] - centres[:, None]) / sigma) ** 2)
    else:
        m = (np.abs(np.arange(n)[None, :] - centres[:, None]) <= (stride - 1) / 2.0).astype(float)
    return (m / m.sum(axis=1, keepdims=True)).astype(np.float32)


class TemplateMatcher:
    """Fast, smooth MI of images against one template (the reward of Eq. 8).

    Holds the smoothed template's bin indices and interpolation weights; each call costs two
    small matrix products, four bincounts and a few hundred logarithms (tens of microseconds).
    See the module docstring for why the images are smoothed and the histogram interpolated.

    template: (H, W) gray image in [0, 255] (uint8 or float); images passed later must have the
    same shape. bins: histogram bins over [0, 256), in [2, 256]. sigma_px: Gaussian std
    (rows = depth, columns = lateral) in pixels, >= 0 (0: plain block means). stride_px:
    sampling step (rows, columns) of the smoothed images, each >= 1.
    """

    def __init__(
        self,
        template: np.ndarray,
        *,
        bins: int = 32,
        sigma_px: tuple[float, float] = (2.0, 36.0),
        stride_px: tuple[int, int] = (4, 8),
    ):
        t = np.asarray(template)
        if t.ndim != 2 or min(t.shape) < 4 or not np.all(np.isfinite(t)):
            raise ValueError(f"template must be a finite 2-D gray image of at least 4x4, got shape {t.shape}")
        self.bins = _check_bins(bins)
        sig = tuple(float(v) for v in sigma_px)
        if len(sig) != 2 or not all(math.isfinite(v) and 0.0 <= v <= 1e4 for v in sig):
            raise ValueError(f"sigma_px must be two values in [0, 1e4] pixels, got {sigma_px!r}")
        stride = tuple(stride_px)
        ok = [isinstance(v, (int, np.integer)) and 1 <= v <= n for v, n in zip(stride, t.shape)]
        if len(stride) != 2 or not all(ok):
            raise ValueError(f"stride_px must be two integers in [1, {t.shape}], got {stride_px!r}")
        self.shape = t.shape
        self.template = np.array(t, copy=True)
        """The template image (a copy)."""
        self.sigma_px, self.stride_px = sig, stride
        self._rows = _smoothing_matrix(t.shape[0], sig[0], stride[0])
        self._cols = _smoothing_matrix(t.shape[1], sig[1], stride[1]).T.copy()
        self._scale = np.float32(self.bins / 256.0)
        low, frac = self._bin_weights(t)
        n = low.size
        b = self.bins
        # the four (template bin, image bin) corners each sample spreads its weight over:
        # flat joint index = template bin * bins + image bin; template part precomputed
        t_low = (low * b).ravel()
        self._joint_base = np.stack([t_low, t_low + 1, t_low + b, t_low + b + 1])
        t_frac = frac.ravel()
        self._joint_tw = np.stack([1.0 - t_frac, 1.0 - t_frac, t_frac, t_frac]).astype(np.float32)
        self._idx = np.empty((4, n), dtype=np.intp)
        self._w = np.empty((4, n), dtype=np.float32)
        t_hist = np.bincount(low.ravel(), 1.0 - t_frac, b) + np.bincount(low.ravel() + 1, t_frac, b)
        self.template_entropy = _soft_entropy(t_hist)
        """Entropy (nats) of the template's smoothed, interpolated histogram."""
        self.self_similarity = self.similarity(t)
        """MI (nats) of the template with itself: the value at the template pose."""
        # for lateral_shift: the template's column profile over its coupled columns
        self._profile, self._coupled = _column_profile(self.template)
        self._shifted: dict[int, np.ndarray] = {}  # per range: the template's terms at every shift

    def lateral_shift(self, image: np.ndarray, max_shift_px: int = 40) -> tuple[int, float]:
        """(shift, correlation): how many columns (lateral pixels) the template's content lies
        shifted to in `image`, from the image's and the template's column profiles (each
        column's mean gray level over depth). The shift is the one, within ±`max_shift_px`,
        with the highest Pearson correlation of the two profiles over the columns coupled in
        both (see :func:`_column_profile`: on a slope the edge of contact, not the target,
        would drive the match) where at least half of the fewer coupled columns overlap; that
        correlation (in [-1, 1]; 0 for a flat profile or too little overlap, and for a best
        shift at the range's edge, which is no peak) says how much to trust it. The lesion's
        contrast dominates the coupled profile, so on a probe moved by d along the array its
        view of the target shifts by about -d (docs/results.md, session 23). About 0.1 ms.

        >>> t = np.full((16, 64), 120.0); t[4:12, 20:30] = 40.0
        >>> m = TemplateMatcher(t)
        >>> m.lateral_shift(np.roll(t, 7, axis=1))[0], round(m.lateral_shift(t)[1], 3)
        (7, 1.0)
        """
        if image.shape != self.shape:
            raise ValueError(f"image must have the template's shape {self.shape}, got {image.shape}")
        n = self.shape[1]
        if not (isinstance(max_shift_px, (int, np.integer)) and 0 <= max_shift_px < n - 1):
            raise ValueError(f"max_shift_px must be an integer in [0, {n - 2}], got {max_shift_px!r}")
        p, mp = _column_profile(image)
        mq = self._coupled
        # every sum over the overlap at shift s (p[i + s] paired with q[i]) in one product
        sums = np.stack([mp, mp * p, mp * p * p]) @ self._shifted_terms(max_shift_px)
        m = 2 * max_shift_px + 1  # shifts per block of sums
        w, sq, sqq, sp, spq, spp = sums[0, :m], sums[0, m:2 * m], sums[0, 2 * m:], sums[1, :m], sums[1, m:2 * m], sums[2, :m]
        enough = w >= max(1.0, 0.5 * min(mp.sum(), mq.sum()))
        wn = np.where(w > 0, w, 1.0)
        cov = spq - sp * sq / wn
        var = np.maximum(spp - sp * sp / wn, 0.0) * np.maximum(sqq - sq * sq / wn, 0.0)
        good = enough & (var > 1e-12)
        if not np.any(good):
            return 0, 0.0  # a flat profile (or template), or nothing coupled, matches nothing
        corr = np.where(good, cov / np.sqrt(np.where(good, var, 1.0)), -1.0)
        best = int(np.argmax(corr))
        shift = best - max_shift_px
        if 0 < max_shift_px == abs(shift):
            return shift, 0.0  # the best at the range's edge is no peak
        return shift, float(corr[best])

    def _shifted_terms(self, max_shift_px: int) -> np.ndarray:
        """(columns, 3 (2 max_shift_px + 1)): the template's coupled mask, profile and squared
        profile, each at every shift s in [-max_shift_px, max_shift_px] (column j holding the
        value of column j - s), side by side."""
        if max_shift_px not in self._shifted:
            n = self.shape[1]
            j = np.arange(n)[:, None] - np.arange(-max_shift_px, max_shift_px + 1)[None, :]
            inside = (j >= 0) & (j < n)
            mq, q = self._coupled, self._profile
            self._shifted[max_shift_px] = np.hstack([np.where(inside, v[np.clip(j, 0, n - 1)], 0.0) for v in (mq, mq * q, mq * q * q)])
        return self._shifted[max_shift_px]

    def _bin_weights(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Smoothed samples as (lower bin index, weight of the upper bin) for interpolation."""
        if image.shape != self.shape:
            raise ValueError(f"image must have the template's shape {self.shape}, got {image.shape}")
        v = self._rows @ (np.asarray(image, dtype=np.float32) @ self._cols)  # this order: 4x faster
        v *= self._scale
        v -= np.float32(0.5)  # bin k's centre is at (k + 0.5) * 256 / bins
        np.clip(v, 0.0, self.bins - 1.0001, out=v)
        low = v.astype(np.intp)
        v -= low
        return low, v

    def entropies(self, image: np.ndarray) -> tuple[float, float, float]:
        """(H(image), H(template), H(joint)) in nats of the smoothed images' interpolated histograms."""
        return self._entropies_of(*self._bin_weights(np.asarray(image)))

    def same_sampling(self, other: "TemplateMatcher") -> bool:
        """Whether `other` smooths, samples and bins images as this one does (so that the
        image's bin weights of one serve the other)."""
        return (self.shape, self.bins, self.sigma_px, self.stride_px) == (other.shape, other.bins, other.sigma_px, other.stride_px)

    def bin_weights(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The image smoothed, sampled and binned as this matcher does: (lower bin index, weight
        of the upper bin) per sample. Pass them to :meth:`similarity` (or
        :meth:`TemplateBank.match`) of any matcher with :meth:`same_sampling` to do this once."""
        return self._bin_weights(np.asarray(image))

    def _entropies_of(self, low: np.ndarray, frac: np.ndarray) -> tuple[float, float, float]:
        """:meth:`entropies` from the image's bin weights (:meth:`_bin_weights`, left unchanged)."""
        low, frac = low.reshape(1, -1), frac.reshape(-1)
        idx, w = self._idx, self._w
        np.add(self._joint_base, low, out=idx)
        _image_corner_weights(frac, w)
        w *= self._joint_tw
        b = self.bins
        joint = np.bincount(idx.reshape(-1), w.reshape(-1), b * b).reshape(b, b)
        return _soft_entropy(joint.sum(axis=0)), self.template_entropy, _soft_entropy(joint)

    def similarity(self, image: np.ndarray, *, weights: tuple[np.ndarray, np.ndarray] | None = None) -> float:
        """Mutual information (nats, >= 0) between `image` and the template; `weights`: the
        image's :meth:`bin_weights` if already computed (`image` is then not read)."""
        h_i, h_t, h_j = self.entropies(image) if weights is None else self._entropies_of(*weights)
        return _mi(h_i, h_t, h_j)

    def relative(self, image: np.ndarray) -> float:
        """MI relative to the template's MI with itself: 1 at the template pose, 0 for a black
        frame (an image very close to the template can score slightly above 1; not clipped)."""
        return self.similarity(image) / self.self_similarity if self.self_similarity > 0 else 0.0

    def normalized(self, image: np.ndarray) -> float:
        """Normalized MI (symmetric uncertainty 2 MI / (H_i + H_t)) in [0, 1]; highest for the
        template itself (below 1: the interpolated histogram spreads even a perfect match)."""
        h_i, h_t, h_j = self.entropies(image)
        return 2.0 * _mi(h_i, h_t, h_j) / (h_i + h_t) if h_i + h_t > 0 else 0.0


class BankMatch(NamedTuple):
    """The best match of an image in a :class:`TemplateBank`."""

    similarity: float
    """MI with the best template relative to that template's MI with itself, at most 1 (0 for a black frame)."""
    mi: float
    """MI (nats) with the best template."""
    shift: int
    """:meth:`TemplateMatcher.lateral_shift` against the best template (columns)."""
    correlation: float
    """The correlation of that shift (in [-1, 1]; 0: no reading)."""
    yaw_deg: float
    """The yaw (degrees) of the best template."""


class TemplateBank:
    """Several templates of one target (e.g. over the yaws a phantom may lie at): an image
    matches the one it is most similar to, relative to each template's MI with itself.

    matchers: one :class:`TemplateMatcher` per template, all of one image shape; yaws_deg: the
    yaw (degrees) of each, reported with the match.

    >>> t = np.repeat(np.arange(0, 256, 2, dtype=np.uint8)[:, None], 128, 1)
    >>> lesion = t.copy(); lesion[40:80, 30:90] = 0
    >>> bank = TemplateBank([TemplateMatcher(t), TemplateMatcher(lesion)], [-5.0, 5.0])
    >>> m = bank.match(lesion)
    >>> round(m.similarity, 3), m.yaw_deg
    (1.0, 5.0)
    """

    def __init__(self, matchers, yaws_deg) -> None:
        self.matchers = list(matchers)
        self.yaws_deg = [float(y) for y in yaws_deg]
        if not self.matchers or len(self.matchers) != len(self.yaws_deg):
            raise ValueError(f"a TemplateBank needs one yaw per template and at least one template, got {len(self.matchers)} and {len(self.yaws_deg)}")
        first = self.matchers[0]
        if any(not isinstance(m, TemplateMatcher) or not m.same_sampling(first) for m in self.matchers):
            raise ValueError("a TemplateBank's templates must be TemplateMatchers of one image shape, binning and smoothing")
        self.shape = first.shape
        # every template's joint-histogram corners and weights side by side, template k's
        # bins offset by k * bins^2, so one bincount fills all the joint histograms
        b2 = first.bins * first.bins
        self._joint_base = np.stack([m._joint_base + k * b2 for k, m in enumerate(self.matchers)])
        self._joint_tw = np.stack([m._joint_tw for m in self.matchers])

    def match(self, image: np.ndarray, *, weights: tuple[np.ndarray, np.ndarray] | None = None) -> BankMatch:
        """The template `image` is most similar to (relative MI; the first of equals), and the
        image's lateral shift against it. The image is smoothed and binned once for all
        (`weights`: its :meth:`TemplateMatcher.bin_weights` if already computed), and the joint
        histograms of all templates are filled by one bincount: the same MI, bit for bit, as
        each template's :meth:`TemplateMatcher.similarity`."""
        first = self.matchers[0]
        low, frac = first._bin_weights(np.asarray(image)) if weights is None else weights
        w = np.empty((4, frac.size), dtype=np.float32)
        _image_corner_weights(frac.reshape(-1), w)
        b = first.bins
        k = len(self.matchers)
        joints = np.bincount((self._joint_base + low.reshape(1, 1, -1)).reshape(-1), (self._joint_tw * w).reshape(-1), k * b * b).reshape(k, b, b)
        marginals = joints.sum(axis=1)  # the image's histogram as each template's joint gives it
        best, best_rel, best_mi = 0, -1.0, 0.0
        for k, m in enumerate(self.matchers):
            mi = _mi(_soft_entropy(marginals[k]), m.template_entropy, _soft_entropy(joints[k]))
            rel = mi / m.self_similarity if m.self_similarity > 0 else 0.0
            if rel > best_rel:
                best, best_rel, best_mi = k, rel, mi
        shift, corr = self.matchers[best].lateral_shift(image)
        return BankMatch(min(1.0, best_rel), best_mi, shift, corr, self.yaws_deg[best])


COUPLED_NEAR_FIELD = 0.125
"""Fraction of the rows, from the top, whose mean tells a coupled column (bright speckle just
under the face) from an uncoupled one (black at every depth; a shadow behind bone is not)."""


def _column_profile(image: np.ndarray, margin: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(profile, coupled): each column's mean gray level over depth, and 1.0 for the columns
    coupled well: whose near-field mean is at least 0.8 of the median (the upper middle value)
    over the columns with any signal, with no column within `margin` that is not (the coupling
    fades over several columns at the edge of contact)."""
    img = np.asarray(image)
    profile = img.mean(axis=0, dtype=np.float64)
    near = img[:max(1, int(round(COUPLED_NEAR_FIELD * img.shape[0])))].mean(axis=0, dtype=np.float64)
    lit = np.sort(near[near > 0])  # np.median costs more than the rest together
    ok = near >= 0.8 * float(lit[len(lit) // 2]) if len(lit) else np.zeros(near.shape, bool)
    poor = np.convolve((~ok).astype(np.float64), np.ones(2 * margin + 1), "same") > 0
    return profile, (~poor).astype(np.float64)


def _image_corner_weights(frac: np.ndarray, out: np.ndarray) -> np.ndarray:
    """The image's share (4, n) float32 of each sample's four joint-histogram corners (template
    lower, upper bin x image lower, upper bin), from its upper-bin weights `frac` (n,), into `out`."""
    out[1] = frac
    out[3] = frac
    np.subtract(np.float32(1.0), frac, out=out[0])
    out[2] = out[0]
    return out


def _soft_entropy(weights: np.ndarray) -> float:
    """Shannon entropy (nats) of a histogram of (possibly fractional) non-negative weights."""
    w = weights[weights > 0]
    total = float(w.sum())
    return math.log(total) - float((w * np.log(w)).sum()) / total if total > 0 else 0.0
