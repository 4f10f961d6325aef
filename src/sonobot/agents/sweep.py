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
neither the target nor the US image (the policy does not know when to stop; the env's
success criterion, a stable image held for 1 s, is met on the way), and it is off in free
air, so the approach is the policy's own.

On a moving phantom the sweep costs more than it finds (docs/results.md, session 19), so it
may be gated on stillness: with ``still_speed_mm_s`` set it acts only while the probe has
moved less than that speed over the last ``still_window_s`` seconds (its own net lateral
displacement, from the arm's forward kinematics, ``info["probe_position"]``): a probe held on
a still phantom circles slowly (2-3 mm/s over 2 s), one that follows a drifting phantom
moves faster. That needs memory, which :class:`Sweeper` keeps, one per policy, for the one env
it drives.

A policy folder (a checkpoint or an ensemble) sweeps when it holds ``sweep.json``:
``{"format": 1, "force_n": 3.0, "period_s": 8.0}``, with ``"still_speed_mm_s"`` (and
``"still_window_s"``) for the gate (``sonobot ensemble --sweep-force`` writes it).

>>> import numpy as np
>>> s = SweepConfig(force_n=3.0, period_s=8.0)
>>> [round(float(v), 3) for v in s.apply(np.zeros(3, np.float32), {"in_contact": True, "time_s": 2.0}, force_scale=15.0)]
[0.2, 0.0, 0.0]
>>> s.apply(np.zeros(3, np.float32), {"in_contact": False, "time_s": 2.0}, force_scale=15.0).tolist()
[0.0, 0.0, 0.0]
"""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

SWEEP_FILE = "sweep.json"
SWEEP_FORMAT = 1


@dataclass(frozen=True)
class SweepConfig:
    """The lateral force turning in a circle that a sweeping policy adds to its command."""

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

    def apply(self, action: np.ndarray, info: dict | None, force_scale: float, bound: float = 1.0) -> np.ndarray:
        """`action` (F2D, `force_scale` N per unit: 15 in the env stack's [-1, 1] scaling, 1 in
        the raw env's newtons) with the sweep added to its x and y while ``info["in_contact"]``,
        clipped to ±`bound` (the action space's bound in the same units); unchanged (the same
        array) in free air. `info`: the env's info of the last step; None or one without the
        keys is refused with a ValueError (the sweep needs the time and the contact)."""
        check_info(info, ("in_contact", "time_s"), "a sweeping policy")
        if not info["in_contact"]:
            return action
        out = np.array(action, dtype=np.float32)
        out[:2] += (self.offset(info["time_s"]) / force_scale).astype(np.float32)
        return np.clip(out, -bound, bound, out=out)


def check_number(owner: str, name: str, value, lo: float, hi: float, open_low: bool = False, open_high: bool = False) -> None:
    """ValueError naming ``owner.name`` unless `value` is a finite number (not a bool) in the
    range from `lo` to `hi` (each end open if asked): the settings checks of the sweep's and the
    US search's configs."""
    ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    ok = ok and (value > lo if open_low else value >= lo) and (value < hi if open_high else value <= hi)
    if not ok:
        left, right = "(" if open_low else "[", ")" if open_high else "]"
        raise ValueError(f"{owner}.{name} must be a number in {left}{lo:g}, {hi:g}{right}, got {value!r}")


def check_info(info, keys, what: str) -> None:
    """ValueError unless `info` is a dict holding every one of `keys`: `what` (the caller, for
    the message) acts on the env's info of the last step."""
    if not isinstance(info, dict) or any(k not in info for k in keys):
        raise ValueError(f"{what} acts on the env's info: act(obs, info) with {list(keys)} in info")


class StillGate:
    """Whether the probe has been still: its net lateral displacement over the last `window_s`
    seconds below `speed_mm_s` times the time (from ``info["probe_position"]`` and
    ``info["time_s"]``). It keeps the track of one env's episode: a step whose time is not later
    than the last one's starts a new episode's track. Used by the sweep's gate and by the
    US search (:mod:`sonobot.agents.search`)."""

    def __init__(self, speed_mm_s: float, window_s: float) -> None:
        self.speed_mm_s, self.window_s = float(speed_mm_s), float(window_s)
        self._track: deque[tuple[float, np.ndarray]] = deque()

    def __call__(self, info: dict, what: str = "a gate on stillness") -> bool:
        """Record the probe's place at this step; whether it has been still over the window
        (never before the episode is `window_s` old). `what` names the caller in the error."""
        check_info(info, ("probe_position", "time_s"), what)
        t, xy = float(info["time_s"]), np.asarray(info["probe_position"], dtype=float)[:2]
        track = self._track
        if track and t <= track[-1][0]:
            track.clear()  # a new episode
        track.append((t, xy))
        while len(track) > 1 and track[1][0] <= t - self.window_s + 1e-9:
            track.popleft()
        t0, xy0 = track[0]
        return t - t0 >= self.window_s - 1e-9 and 1e3 * float(np.linalg.norm(xy - xy0)) < self.speed_mm_s * (t - t0)


class Sweeper:
    """A sweep with the memory its stillness gate needs: ``sweeper(action, info)`` is
    `action` with the sweep added where the config's contact and stillness conditions hold.
    One per policy; it drives one env at a time (a step whose ``info["time_s"]`` is not later
    than the last one's starts a new episode's memory)."""

    def __init__(self, config: SweepConfig, force_scale: float, bound: float = 1.0) -> None:
        """`force_scale`, `bound`: as in :meth:`SweepConfig.apply`."""
        self.config, self.force_scale, self.bound = config, float(force_scale), float(bound)
        c = config
        self._gate = None if c.still_speed_mm_s is None else StillGate(c.still_speed_mm_s, c.still_window_s)

    def still(self, info: dict) -> bool:
        """Record the probe's place at this step; whether it has moved less than the gate's
        speed over the gate's window (True without a gate)."""
        return True if self._gate is None else self._gate(info, "a sweep gated on stillness")

    def __call__(self, action: np.ndarray, info: dict | None) -> np.ndarray:
        still = self.still(info) if isinstance(info, dict) else True  # apply() refuses a missing info
        return self.config.apply(action, info, self.force_scale, self.bound) if still else action


def read_sweep(folder: str | Path) -> SweepConfig | None:
    """The sweep of the policy folder `folder` (its sweep.json), or None if it has none;
    ValueError naming the file if it is corrupt or its settings are out of range."""
    path = Path(folder) / SWEEP_FILE
    if not path.exists():
        return None
    try:
        spec = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"policy sweep {path} is corrupt: {exc}") from None
    fields = set(asdict(SweepConfig()))
    if not isinstance(spec, dict) or spec.get("format") != SWEEP_FORMAT or set(spec) - {"format"} - fields:
        raise ValueError(f"policy sweep {path}: want format {SWEEP_FORMAT} and only {sorted(fields)}, got {spec!r}")
    try:
        return SweepConfig(**{k: v for k, v in spec.items() if k != "format"})
    except ValueError as exc:
        raise ValueError(f"policy sweep {path}: {exc}") from None


def write_sweep(folder: str | Path, sweep: SweepConfig) -> Path:
    """Write `sweep` as `folder`/sweep.json (the folder must exist); returns the file."""
    path = Path(folder) / SWEEP_FILE
    settings = {k: v for k, v in asdict(sweep).items() if not (k.startswith("still_") and sweep.still_speed_mm_s is None)}
    path.write_text(json.dumps({"format": SWEEP_FORMAT, **settings}, indent=2))
    return path
