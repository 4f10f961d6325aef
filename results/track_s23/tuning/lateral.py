"""The lesion's offset along the array, read from the US image (session 23 prototype)."""
import numpy as np

MM_PER_PX = 40.0 / 128

def lateral_offset(image, template, max_shift=40):
    """(mm, correlation): where the probe sits along the array relative to the template's view,
    from the best normalized correlation of the two images' column profiles."""
    p = image.mean(axis=0); q = template.mean(axis=0)
    best, bs = -2.0, 0
    for s in range(-max_shift, max_shift + 1):
        a = p[max(0, s):len(p) + min(0, s)]; b = q[max(0, -s):len(q) + min(0, -s)]
        a = a - a.mean(); b = b - b.mean()
        c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b) + 1e-9))
        if c > best: best, bs = c, s
    return -bs * MM_PER_PX, best


def band_rows(template, keep=0.5):
    """The template's rows whose lateral contrast (std over columns of the row, rows smoothed over
    5) is at least `keep` of the highest: the depth band of the target."""
    t = np.asarray(template, dtype=float)
    k = np.ones(5) / 5
    sm = np.apply_along_axis(lambda c: np.convolve(c, k, "same"), 0, t)
    sd = sm.std(axis=1)
    return np.where(sd >= keep * sd.max())[0]


def lateral_offset_band(image, template, rows, max_shift=40):
    """lateral_offset on the rows `rows` only."""
    return lateral_offset(np.asarray(image)[rows], np.asarray(template)[rows], max_shift)
