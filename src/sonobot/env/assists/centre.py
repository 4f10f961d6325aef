"""Centre the target along the probe's array by what the US image shows.

The camera-only policy knows where the target lies only as well as its state encodes it: on
phantom 2, which the moving cells of Table I miss most, the probe sat 4-5 mm off the target
(median, in contact) and the similarity is above the success threshold only within about
3 mm. The US image knows better along one axis. Its column profile (each column's mean over
depth) is dominated by the lesion's contrast, so matching it with the template's profile
says how far along the array the probe sits from the template's view
(:meth:`sonobot.ultrasound.TemplateMatcher.lateral_shift`; the env gives it as
``info["us_lateral_offset"]`` with the match's correlation as ``info["us_lateral_match"]``,
against the best template of its test-time yaw bank, which needs no true pose).
On phantom 2 in the shipped ensemble's episodes that reading erred by a median 1.2-2 mm
while the probe was within 6 mm of the target across the array (session 23,
``results/track_s23/tuning/centre_diag.py``, with the first version of the reading, which
reads phantom 2's fully coupled views as the present one does). Across the array the image
gives no sign.

:class:`USCentrer` adds to the policy's lateral command a force of `gain_n_per_mm` per mm of
that offset, against it, while the probe touches and the match is at least `min_match`
(farther than ~6 mm across the array the lesion leaves the plane, the profiles no longer
match, and the reading is dropped). It needs no state: each step reads that step's image.
The policy keeps doing what it does across the array and in the press, and wherever the
image does not show the target. The settings were chosen on Table I's tuning seeds 9000+
(``results/track_s23/tuning/``), not on the seeds it is reported on.

>>> CentreConfig().gain_n_per_mm
3.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonobot.env.assists.base import Assist, check_number


@dataclass(frozen=True)
class CentreConfig:
    """Settings of :class:`USCentrer` (defaults: the ones chosen on Table I's tuning seeds)."""

    gain_n_per_mm: float = 3.0
    """Lateral force (N, in (0, 100]) per mm of the offset the US image reads along the array,
    added against it: about three times the shipped ensemble's own gain in contact (0.06-0.07
    of the bound per mm, ~1 N/mm), so the image, where it reads, outweighs the camera."""
    min_match: float = 0.5
    """Least correlation (in [-1, 1]) of the image's column profile with the template's
    (``info["us_lateral_match"]``) at which the reading is used."""

    def __post_init__(self) -> None:
        check_number("CentreConfig", "gain_n_per_mm", self.gain_n_per_mm, 0, 100, open_low=True)
        check_number("CentreConfig", "min_match", self.min_match, -1, 1)


class USCentrer(Assist):
    """The centring as an assist: the policy's F2D action with the US image's lateral offset
    pushed against (see the module). It needs no memory; deterministic."""

    name = "us_centre"
    config_class = CentreConfig
    info_keys = ("in_contact", "us_lateral_offset", "us_lateral_match")

    def restart(self) -> None:
        self.per_m = 1e3 * self.config.gain_n_per_mm / self.force_scale  # action units per metre
        self.centred = False
        """Whether the last action was moved by the image's reading."""

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        self.centred = False
        offset = np.asarray(info["us_lateral_offset"], dtype=float)
        match = float(info["us_lateral_match"])
        if offset.shape != (3,):
            raise ValueError(f"info['us_lateral_offset'] must be a world 3-vector (m), got shape {offset.shape}")
        if not info["in_contact"] or not math.isfinite(match) or match < self.config.min_match or not np.all(np.isfinite(offset)):
            return action
        out = np.array(action, dtype=np.float32)
        out[:2] = np.clip(out[:2] - self.per_m * offset[:2], -self.bound, self.bound)
        self.centred = True
        return out
