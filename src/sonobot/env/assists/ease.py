"""Ease the press while a policy pushes sideways with all it has and the probe does not move.

On a slope, a press of F newtons pushes the probe down the slope by about F·tan θ (on the
dome's rim, 44°, a 15 N press pushes ~14.5 N: docs/results.md, "Robustness"), as much as the
lateral bound of the action. A policy that wants to climb towards the dome's top then pushes
sideways at the bound while the probe stays where it is, and if the phantom is shifted by hand
meanwhile, the flank drives into the probe faster than the probe's 3 cm/s may yield: a
force-limit stop (two traces of the shipped ensemble on the moving dome, session 22).

:class:`PressEaser` lightens the normal command then: while the probe touches, its lateral
command's norm is above `lateral_above` of the bound and the probe has moved less than
`still_speed_mm_s` over the last `window_s` of contact, the normal command is multiplied by
`factor`. Nothing changes in free air, while the probe slides, or while the policy's lateral
command is moderate, so on a flat phantom held on its target the policy's command passes
unchanged. It reads neither the target nor the US image: only the contact (read from the F/T sensor),
the time and the probe's position (the arm's forward kinematics), all in the sensor part of
``info``. The settings were chosen on
Table I's tuning seeds 9000+ (``results/ease_s22/tuning/``), not on the seeds it is reported on.

>>> EaseConfig().factor
0.5
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sonobot.env.assists.base import Assist, StillGate, check_number


@dataclass(frozen=True)
class EaseConfig:
    """Settings of :class:`PressEaser` (defaults: the ones chosen on Table I's tuning seeds)."""

    lateral_above: float = 0.8
    """Norm of the lateral command (x, y), as a fraction of the action bound (in (0, 1.5]),
    above which the policy pushes sideways with all it has."""
    still_speed_mm_s: float = 10.0
    """The probe is stuck when it moved less than this (mm/s, in (0, 100]) over `window_s`."""
    window_s: float = 0.5
    """Seconds of contact (in (0, 10]) that the stuck test looks back over; none is stuck before
    the probe has touched this long."""
    factor: float = 0.5
    """What the normal command is multiplied by while stuck (in [0, 1): 0.5 halves the press)."""

    def __post_init__(self) -> None:
        check_number("EaseConfig", "lateral_above", self.lateral_above, 0, 1.5, open_low=True)
        check_number("EaseConfig", "still_speed_mm_s", self.still_speed_mm_s, 0, 100, open_low=True)
        check_number("EaseConfig", "window_s", self.window_s, 0, 10, open_low=True)
        check_number("EaseConfig", "factor", self.factor, 0, 1, open_high=True)


class PressEaser(Assist):
    """The easing as an assist: the policy's F2D action with its normal command eased while
    stuck (see the module). Deterministic."""

    name = "ease_press"
    config_class = EaseConfig
    info_keys = ("in_contact", "time_s", "probe_position")

    def restart(self) -> None:
        self._gate: StillGate | None = None  # the track of the current contact; None in free air
        self.eased = False
        """Whether the last action had its press eased."""

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        self.eased = False
        if not info["in_contact"]:
            self._gate = None  # free air: the next contact starts a new track
            return action
        if self._gate is None:
            self._gate = StillGate(self.config.still_speed_mm_s, self.config.window_s)
        stuck = self._gate(info, "easing the press")  # every step in contact extends the track
        a = np.asarray(action)
        if not (stuck and float(np.hypot(a[0], a[1])) > self.config.lateral_above * self.bound):
            return action
        out = np.array(action, dtype=np.float32)
        out[2] *= self.config.factor
        self.eased = True
        return out
