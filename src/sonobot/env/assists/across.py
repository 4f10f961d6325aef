"""A higher gain across the probe's array while the probe touches.

Across the array (world y: the probe face is held square to the table, its array along world
x) the US image gives no sign of where the target lies (:mod:`sonobot.env.assists.centre`), so
there the policy's camera-based command is all the probe has. On the moving phantom 2 it
acts like a proportional servo that trails a drifting target: in traced misses the probe
followed the target 4-8 mm behind for seconds, its command across the array at 0.2-0.5 of
the bound (docs/results.md, "The desired force in the surface's frame", session 32).
:class:`AcrossGain` multiplies the policy's command across the array by `gain` while the
probe touches (clipped to the bound), which shortens that lag in proportion; in free air,
where the probe moves at the admittance's free speed anyway, it does nothing. Along the
array the centring by the US image has the last word already. The gain was chosen on
Table I's tuning seeds 9000+ (``results/across_s32/tuning/``), not on the seeds it is
reported on.

On a slope the gain can act only where the surface is nearly flat: with ``max_tilt_deg``
below 90 it applies while the contact normal read from the measured force
(:func:`sonobot.control.surface.surface_normal`) is tilted at most that far from the
vertical. On the dome (phantom 3, whose lesion lies under a part of the flank tilted by
about 12°) the ungated gain drove the probe past the target down the flank on the fresh
seed set (session 32), where the trailing it is meant to shorten is not the fault; on
phantom 2's flat top the friction of the couplant tilts the measured force by at most
atan 0.08 ≈ 5°, so a gate above that leaves the gain acting there (session 33).

>>> AcrossConfig().gain
1.6
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonobot.control.surface import surface_normal
from sonobot.env.assists.base import Assist, check_info, check_number
ACROSS_AXIS = 1
"""The world axis across the probe's array (y: the array lies along world x)."""


@dataclass(frozen=True)
class AcrossConfig:
    """Settings of :class:`AcrossGain` (default: the one chosen on Table I's tuning seeds)."""

    gain: float = 1.6
    """Factor (in (0, 10]) on the policy's command across the array while the probe touches."""
    max_tilt_deg: float = 90.0
    """Largest tilt (degrees, in (0, 90]) from the vertical of the contact normal read from the
    measured force at which the gain acts; 90: on any slope (session 32's finisher)."""

    def __post_init__(self) -> None:
        check_number("AcrossConfig", "gain", self.gain, 0, 10, open_low=True)
        check_number("AcrossConfig", "max_tilt_deg", self.max_tilt_deg, 0, 90, open_low=True)


class AcrossGain(Assist):
    """The gain as an assist: the policy's F2D action with its component across the array
    times the gain while the probe touches (see the module). No memory; deterministic."""

    name = "across_gain"
    config_class = AcrossConfig
    info_keys = ("in_contact",)
    """(and ``contact_force``, the F/T force, when gated by the tilt)"""

    def restart(self) -> None:
        self._min_up = math.cos(math.radians(self.config.max_tilt_deg))  # the gate as the normal's least z

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        if not info["in_contact"] or not self._flat_enough(info):
            return action
        out = np.array(action, dtype=np.float32)
        out[ACROSS_AXIS] = np.clip(out[ACROSS_AXIS] * self.config.gain, -self.bound, self.bound)
        return out

    def _flat_enough(self, info: dict) -> bool:
        """Whether the contact normal is tilted at most ``max_tilt_deg`` (always, ungated)."""
        if self.config.max_tilt_deg >= 90.0:
            return True
        check_info(info, ("contact_force",), "the gain across the array gated by the tilt")
        # the tilt as measured: the surface frame's cap of 60° (DEFAULT_MAX_TILT_DEG) would hold a gate above it open
        return float(surface_normal(info["contact_force"], max_tilt_deg=89.0)[2]) >= self._min_up
