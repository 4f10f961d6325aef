"""Mutual information between a B-mode image and a template (the paper's Eq. 8).

MI = sum_{a,b} p(a, b) log(p(a, b) / (p(a) p(b))) in nats, from the joint histogram of the
two images' gray levels, each quantized into `bins` equal bins over the fixed range [0, 256)
(uint8 gray levels; no per-image range, so a black image has zero entropy and MI = 0).
The normalized variant is the symmetric uncertainty 2 MI / (H(image) + H(template)) in [0, 1].

Smoothing (:class:`TemplateMatcher`): on raw speckle MI is a needle (the speckle pattern only
matches itself within a fraction of a millimetre), so the matcher compares block means of
`block` x `block` pixels (default 8: 2.5 mm lateral x 3.75 mm deep at the default 128 x 128,
40 x 60 mm). Block means average the speckle away and keep the anatomy (lesion, bone, surface),
so MI falls smoothly over the 0-20 mm an agent must climb.

>>> import numpy as np
>>> t = np.repeat(np.arange(0, 256, 2, dtype=np.uint8)[None], 128, 0)
>>> m = TemplateMatcher(t, bins=16, block=4)
>>> round(m.similarity(t), 3), round(m.normalized(t), 3), m.similarity(np.zeros_like(t))
(2.773, 1.0, 0.0)
"""

from __future__ import annotations

import math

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
    return max(h_i + h_t - h_j, 0.0)


def normalized_mutual_information(image: np.ndarray, template_q: np.ndarray, bins: int = 24) -> float:
    """Symmetric uncertainty 2 MI / (H(image) + H(template)) in [0, 1] (0 if both are flat)."""
    bins = _check_bins(bins)
    h_i, h_t, h_j = _entropies(quantize(image, bins), np.asarray(template_q), bins)
    return 2.0 * max(h_i + h_t - h_j, 0.0) / (h_i + h_t) if h_i + h_t > 0 else 0.0


def _block_mean_matrix(n: int, block: int) -> np.ndarray:
    """(n // block, n) float32 matrix averaging consecutive runs of `block` samples (a trailing
    remainder of fewer than `block` samples is dropped)."""
    m = np.zeros((n // block, n), dtype=np.float32)
    for i in range(n // block):
        m[i, i * block : (i + 1) * block] = 1.0 / block
    return m


class TemplateMatcher:
    """Fast MI of images against one template: holds the block-averaged, quantized template,
    its histogram and an x log x table, so each call is a few small matrix products and one
    bincount (tens of microseconds at 128 x 128).

    template: (H, W) gray image in [0, 255] (uint8 or float); images passed later must have the
    same shape. bins: histogram bins over [0, 256), in [2, 256] (default 24). block: side of
    the square blocks (pixels) averaged before the histogram, >= 1 and at most min(H, W) // 4.
    """

    def __init__(self, template: np.ndarray, *, bins: int = 24, block: int = 8):
        t = np.asarray(template)
        if t.ndim != 2 or not np.all(np.isfinite(t)):
            raise ValueError(f"template must be a finite 2-D gray image, got shape {t.shape}")
        self.bins = _check_bins(bins)
        max_block = min(t.shape) // 4
        if not (isinstance(block, (int, np.integer)) and 1 <= block <= max_block):
            raise ValueError(f"block must be an integer in [1, {max_block}] for a {t.shape} template, got {block!r}")
        self.block = int(block)
        self.shape = t.shape
        self._rows = _block_mean_matrix(t.shape[0], self.block)
        self._cols = _block_mean_matrix(t.shape[1], self.block).T.copy()
        self._scale = np.float32(self.bins / 256.0)
        self.template_q = self._quantize(t)
        self._offset = (self.template_q * self.bins).ravel()
        n = self.template_q.size
        self._n = n
        counts = np.arange(n + 1, dtype=np.float64)
        self._xlogx = counts * np.log(np.maximum(counts, 1.0))  # c log c for every possible count
        self._log_n = math.log(n)
        self.template_entropy = self._entropy(np.bincount(self._offset // self.bins, minlength=self.bins))
        self._buf = np.empty(self.shape, dtype=np.float32)

    def _quantize(self, image: np.ndarray) -> np.ndarray:
        """Block means of `image`, quantized to bin indices (intp, (H // block, W // block))."""
        if image.shape != self.shape:
            raise ValueError(f"image must have the template's shape {self.shape}, got {image.shape}")
        means = self._rows @ np.asarray(image, dtype=np.float32) @ self._cols
        means *= self._scale
        np.clip(means, 0, self.bins - 1, out=means)
        return means.astype(np.intp)

    def _entropy(self, counts: np.ndarray) -> float:
        return self._log_n - float(self._xlogx[counts].sum()) / self._n

    def entropies(self, image: np.ndarray) -> tuple[float, float, float]:
        """(H(image), H(template), H(joint)) in nats of the block-averaged, quantized images."""
        iq = self._quantize(np.asarray(image)).ravel()
        joint = np.bincount(self._offset + iq, minlength=self.bins * self.bins)
        return self._entropy(np.bincount(iq, minlength=self.bins)), self.template_entropy, self._entropy(joint)

    def similarity(self, image: np.ndarray) -> float:
        """Mutual information (nats, >= 0) between `image` and the template, Eq. 8."""
        h_i, h_t, h_j = self.entropies(image)
        return max(h_i + h_t - h_j, 0.0)

    def normalized(self, image: np.ndarray) -> float:
        """Normalized MI (symmetric uncertainty) in [0, 1]; 1 for the template itself."""
        h_i, h_t, h_j = self.entropies(image)
        return 2.0 * max(h_i + h_t - h_j, 0.0) / (h_i + h_t) if h_i + h_t > 0 else 0.0
