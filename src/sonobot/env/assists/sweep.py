"""A fixed scanning motion added to a policy's force command while the probe touches.

A policy that sees only the camera cannot know where on some phantoms the target lies to
the millimetre: the dome looks the same at every yaw, so its target is known only to within
an arc of ±5 mm, and the state's precision is of that order on the others (docs/results.md,
"The phantom's yaw"). The privileged controller blind to the yaw images the static dome in
90% of the Table I trials and in 100% when it sweeps along that arc, but a sweep taught by
DAgger did not carry over into the learnt policy. This is the sweep added from outside: while
the probe touches, a lateral force of constant magnitude turning once per period,
``force_n * (sin 2πt/T, cos 2πt/T, 0)`` N (t: the episode's simulated time), is added to the
policy's command. Through the admittance law it moves the probe round a small circle about
where the policy holds it, so the image plane passes over the points nearby. It reads
neither the target nor the US image, only the contact read from the F/T sensor and the time
(the policy does not know when to stop; the env's success criterion, a stable image held for
1 s, is met on the way), and it is off in free air, so the approach is the policy's own.

On a moving phantom the sweep costs more than it finds (docs/results.md, session 19), so it
may be gated on stillness: with ``still_speed_mm_s`` set it acts only while the probe has
moved less than that speed over the last ``still_window_s`` seconds (its own net lateral
displacement, from the arm's forward kinematics, ``info["probe_position"]``): a probe held on
a still phantom circles slowly (2-3 mm/s over 2 s), one that follows a drifting phantom
moves faster. That needs memory, which :class:`Sweep` keeps over its episode.

It is an assist (:class:`Sweep`, ``{"name": "sweep", ...}`` in a list of assists): a policy
folder holds the policy only, never a sweep.

>>> SweepConfig(force_n=3.0, period_s=8.0).offset(2.0).round(3).tolist()
[3.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sonobot.env.assists.base import Assist, StillGate, check_number


@dataclass(frozen=True)
class SweepConfig:
    """The lateral force turning in a circle that the sweep adds to the policy's command."""

    force_n: float = 3.0
    """Magnitude (N) of the lateral force added while the probe touches (0 < force_n <= 15,
    the action bound). 3 N at the admittance's 500 N·s/m is 6 mm/s of lateral drive before
    the policy's own correction and the friction take their share."""
    period_s: float = 8.0
    """Simulated seconds (> 0, <= 600) for the force to turn once round the circle."""
    still_speed_mm_s: float | None = None
    """The stillness gate: sweep only while the probe's net lateral displacement over the last
    `still_window_s` is below this speed (mm/s, > 0, <= 100); None: sweep whenever in contact."""
    still_window_s: float = 2.0
    """Window (s, > 0, <= 20) of the stillness gate; none is still before the episode is this old."""

    def __post_init__(self) -> None:
        for name, hi in (("force_n", 15.0), ("period_s", 600.0), ("still_speed_mm_s", 100.0), ("still_window_s", 20.0)):
            if not (name == "still_speed_mm_s" and self.still_speed_mm_s is None):
                check_number("SweepConfig", name, getattr(self, name), 0.0, hi, open_low=True)

    def offset(self, time_s: float) -> np.ndarray:
        """The force (N, world x and y) added at simulated time `time_s` (s)."""
        phase = 2.0 * math.pi * float(time_s) / self.period_s
        return self.force_n * np.array([math.sin(phase), math.cos(phase)])


class Sweep(Assist):
    """The sweep as an assist: the action with :meth:`SweepConfig.offset` added to its x and y
    (in the stack's units, clipped to its bound) while ``info["in_contact"]`` and, with the
    gate, the probe has been still; unchanged (the same array) otherwise. Deterministic."""

    name = "sweep"
    config_class = SweepConfig
    info_keys = ("in_contact", "time_s")

    def restart(self) -> None:
        c = self.config
        self._gate = None if c.still_speed_mm_s is None else StillGate(c.still_speed_mm_s, c.still_window_s)

    def still(self, info: dict) -> bool:
        """Record the probe's place at this step; whether it has moved less than the gate's
        speed over the gate's window (True without a gate)."""
        return True if self._gate is None else self._gate(info, "the sweep gated on stillness")

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        if not self.still(info) or not info["in_contact"]:
            return action
        out = np.array(action, dtype=np.float32)
        out[:2] += (self.config.offset(info["time_s"]) / self.force_scale).astype(np.float32)
        return np.clip(out, -self.bound, self.bound, out=out)
