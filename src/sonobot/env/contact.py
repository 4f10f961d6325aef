"""Contact as a real system reads it: from the F/T sensor, with hysteresis.

The simulator knows whether the probe touches the phantom (PyBullet's contact points, noise
free); a robot knows only what its force/torque sensor measures. :class:`ForceContact` calls
the probe in contact once the measured force's magnitude reaches `on_n` newtons and out of
contact once it falls below `off_n`: between the two the last state holds, so the sensor's
noise (0.05 N per axis: a magnitude of ~0.08 N, below 0.2 N in free air over the privileged
controller's episodes) never flickers the state, and a light touch below `on_n` is not
contact. Pure numpy; the env keeps one and restarts it at every reset.

>>> contact = ForceContact()
>>> [contact.update(np.array([0.0, 0.0, -f])) for f in (0.1, 0.6, 0.4, 0.2, 0.4)]
[False, True, True, False, False]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactConfig:
    """Thresholds of :class:`ForceContact`."""

    on_n: float = 0.5
    """Force magnitude (N, in (0, 100]) at or above which the probe is in contact: over six
    times the magnitude of the sensor's noise, and far below any imaging force (>= 3 N)."""
    off_n: float = 0.25
    """Force magnitude (N, in [0, on_n)) below which a probe in contact has left the surface."""

    def __post_init__(self) -> None:
        for name, value in (("on_n", self.on_n), ("off_n", self.off_n)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"ContactConfig.{name} must be a finite force (N), got {value!r}")
        if not (0 < self.on_n <= 100 and 0 <= self.off_n < self.on_n):
            raise ValueError(f"ContactConfig needs 0 <= off_n < on_n <= 100 N, got off_n={self.off_n!r}, on_n={self.on_n!r}")


class ForceContact:
    """Contact state from F/T readings (see the module); :meth:`reset` forgets it."""

    def __init__(self, config: ContactConfig | None = None) -> None:
        self.config = config or ContactConfig()
        self.in_contact = False
        """The state after the last reading."""

    def reset(self) -> None:
        """A new episode: out of contact until a reading says otherwise."""
        self.in_contact = False

    def update(self, force: np.ndarray) -> bool:
        """The contact state after the reading `force` (N, 3-vector, any frame); ValueError
        for anything but three finite numbers, the state unchanged."""
        try:
            f = np.asarray(force, dtype=float)
        except (TypeError, ValueError):
            f = np.full(1, np.nan)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise ValueError(f"ForceContact needs a force reading of three finite numbers (N), got {force!r}")
        magnitude = float(np.linalg.norm(f))
        self.in_contact = magnitude >= (self.config.off_n if self.in_contact else self.config.on_n)
        return self.in_contact
