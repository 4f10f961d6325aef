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
unchanged. It reads neither the target nor the US image: only the contact, the time and the
probe's position (the arm's forward kinematics), all in ``info``. The settings were chosen on
Table I's tuning seeds 9000+ (``results/ease_s22/tuning/``), not on the seeds it is reported on.

>>> import numpy as np
>>> easer = PressEaser(EaseConfig(window_s=0.2))
>>> steps = [{"in_contact": True, "time_s": 0.1 * k, "probe_position": np.zeros(3)} for k in range(1, 5)]
>>> [round(float(easer(np.array([1.0, 0.0, -1.0], np.float32), info)[2]), 2) for info in steps]
[-1.0, -1.0, -0.5, -0.5]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sonobot.agents.sweep import StillGate, check_info, check_number

INFO_KEYS = ("in_contact", "time_s", "probe_position")
"""What the easer reads from the env's info each step."""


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


class PressEaser:
    """``easer(action, info)``: the policy's F2D `action` with its normal command eased while
    stuck (see the module). One per policy; it drives one env at a time (a step whose
    ``info["time_s"]`` is not later than the last one's starts a new episode). Deterministic."""

    def __init__(self, config: EaseConfig | None = None, bound: float = 1.0) -> None:
        """`bound`: the action space's bound (1 in the env stack's [-1, 1] scaling, 15 in the raw
        env's newtons)."""
        self.config = config or EaseConfig()
        check_number("PressEaser", "bound", bound, 0, 1e3, open_low=True)
        self.bound = float(bound)
        self._gate: StillGate | None = None  # the track of the current contact; None in free air
        self._t_last = -np.inf
        self.eased = False
        """Whether the last action had its press eased."""

    def __call__(self, action: np.ndarray, info: dict | None) -> np.ndarray:
        check_info(info, INFO_KEYS, "easing the press")
        t = float(info["time_s"])
        if t <= self._t_last or not info["in_contact"]:
            self._gate = None  # a new episode, or free air: the next contact starts a new track
        self._t_last = t
        self.eased = False
        if not info["in_contact"]:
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


EASE_HELP = "ease the policy's press while it pushes sideways at the bound and the probe is stuck (sonobot.agents.ease)"
EASE_SETTINGS_HELP = "EaseConfig fields of --ease-press as a JSON object, e.g. '{\"factor\": 0.3}' (default: EaseConfig's defaults)"


def easer_for(policy, config: EaseConfig | None = None) -> PressEaser:
    """A :class:`PressEaser` for a loaded policy; ValueError naming the policy unless it acts by
    force (F2D): the easer scales a force."""
    from sonobot.agents.policy import check_acts_by_force

    check_acts_by_force(policy.config.action_mode, f"--ease-press scales a force (policy {policy.path})")
    return PressEaser(config)
