"""A search on the US image's similarity that finishes what a camera-only policy began.

A policy that sees only the camera learns where the target lies *on the phantoms it was
trained on*; on an unseen one, such as the lumbar spine without retraining, it presses where
a familiar phantom would keep its target (docs/results.md, "Spine": a median 24 mm beside
the vertebra). Nothing in the camera image says where the target is; the US image does.
This search reads the one number of it that the env reports, the similarity to the template
(``info["us_similarity"]``, relative MI), and climbs it:

* It starts once the probe touches and the policy has settled (the probe moved less than
  `still_speed_mm_s` over `still_window_s`, :class:`sonobot.env.assists.base.StillGate`): the
  approach, and wherever the policy chose to press, are the policy's own. It stops, handing
  the command back to the policy, when the contact is lost.
* Searching, it takes over the lateral command: a proportional servo, `gain_n_per_m` N per
  metre, onto a centre plus a Lissajous scan of `amplitude_mm` (x at one turn per
  `period_s`, y at two). The US image is a plane along
  the array (probe x, world x) and thin across it, so the similarity falls off within a few
  millimetres in y and over centimetres in x: the scan crosses the plane's thin direction
  quickly and walks along the array. The normal command stays the one the policy settled
  with (`hold_press`): a policy's press depends on how far it believes the target is, and
  the search takes the probe away from where the policy believes it (the shipped phantom-1
  policy, moved 15 mm off its place on the spine, eased to 1-3 N, below the safe band).
* Every step the centre moves `step_fraction` of the way to the similarity-weighted mean of
  the probe positions of the last scan period (weights exp((s - s_max) / `temperature`),
  s smoothed over three steps), at most `max_speed_mm_s` and never farther than
  `max_radius_mm` from where the search began. The scan shrinks as the similarity of the
  last second rises from `similarity_floor` to `similarity_goal` (to `min_amplitude` of its
  size), so that it holds still on a view good enough for the env's success (its mean over
  the 1 s hold at least 0.65). Along the array it keeps its size (`keep_along`) until a view
  of the last period reached `similarity_goal`: beside a vertebra the ridge is flat and its
  peak sharp, and a scan shrunk on the flat part never reached the peak (session 21).
* While no view rises above the plateau beside the target (the mean of the last three
  similarities below `seen_similarity`), the scan across the array grows by its own size
  every `grow_s` seconds, up to `max_growth` times: a search begun farther across the array
  than the scan reaches would otherwise wander on the plateau. The grown scan turns slower by
  its growth (`grow_slower`), so that its set-point moves no faster than the ungrown scan's:
  the probe slides at most ~25 mm/s under the lateral bound, and at the ungrown rate it
  swung ±8-9 mm however far the set-point swung (a tuning trace, session 21).

It reads neither the target nor the phantom's pose: only the contact (read from the F/T
sensor), the probe's position (the arm's forward kinematics), the time and the similarity
(to the env's test-time yaw bank), all in the sensor part of ``info``. Every setting
was chosen on tuning seeds 9000-9099 of the spine (``results/us_search_s20/tuning/``,
``results/us_search_s21/tuning/``), not on the seeds it is reported on (docs/results.md, "A
search on the US similarity"). On a moving
phantom it would hold the centre still while the phantom moves: it is meant for still ones.

>>> SearchConfig(max_growth=1.0).amplitude_mm
(10.0, 8.0)
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from sonobot.env.assists.base import Assist, StillGate, check_number


@dataclass(frozen=True)
class SearchConfig:
    """Settings of :class:`USSearch` (defaults: the ones chosen on the spine's tuning seeds)."""

    gain_n_per_m: float = 1500.0
    """Lateral force (N) per metre between the probe and the scan's set-point (> 0, <= 1e5): the
    privileged controller's lateral gain, 1 mm → 1.5 N, clipped to the action bound."""
    amplitude_mm: tuple[float, float] = (10.0, 8.0)
    """Half widths (mm, world x and y, each in (0, 50]) of the Lissajous scan about the centre."""
    period_s: float = 3.0
    """Seconds (in (0, 60]) per scan turn in x (y turns twice); also the window of positions
    and similarities the centre is moved by."""
    step_fraction: float = 0.2
    """Fraction (in (0, 1]) of the way to the similarity-weighted mean position that the centre
    moves per step."""
    temperature: float = 0.05
    """Similarity scale (> 0, <= 10) of the weights exp((s - s_max) / temperature): 0.05 gives a
    view 0.1 below the best of the window an e^-2 ≈ 0.14 weight."""
    max_speed_mm_s: float = 15.0
    """Fastest the centre moves (mm/s, in (0, 200])."""
    max_radius_mm: float = 30.0
    """Farthest the centre goes (mm, in (0, 200]) from where the search began."""
    similarity_goal: float = 0.75
    """Mean similarity of the last second (relative MI, in (0, 1]) at which the scan is smallest:
    the success threshold (0.65) plus a margin for the speckle of single frames."""
    similarity_floor: float = 0.4
    """Mean similarity (in [0, similarity_goal)) at or below which the scan is at full size: the
    plane beside any target reads 0.3-0.4 (docs/results.md, the spine's similarity map)."""
    min_amplitude: float = 0.15
    """Fraction (in [0, 1]) of `amplitude_mm` the scan keeps at the goal, so the centre still
    sees a slope."""
    still_speed_mm_s: float = 5.0
    """The policy has settled when the probe moved less than this (mm/s, in (0, 100]) over
    `still_window_s`; the search starts then."""
    still_window_s: float = 1.0
    """Window (s, in (0, 20]) of the settling test."""
    seen_similarity: float = 0.45
    """A view above the plateau (relative MI, in (0, 1]): the mean of the last three steps at
    least this stops the scan across the array from growing, and sets it back to its size."""
    grow_s: float = 3.0
    """Seconds (in (0, 60]) without such a view for the scan across the array to grow by its size."""
    max_growth: float = 2.5
    """The most (in [1, 10]) the scan across the array grows: 2.5 × 8 mm = ±20 mm."""
    hold_press: bool = True
    """Keep the normal command the policy gave when the search began (False: follow the policy's)."""
    keep_along: float = 1.0
    """Fraction (in [0, 1]) of its size that the scan along the array keeps until a view (the
    mean of three steps) of the last `period_s` reaches `similarity_goal`: beside a vertebra
    the ridge is flat along the array (0.62-0.72 from 4 to 16 mm) and its peak sharp (within
    ±3 mm), so a scan shrunk on the flat part never reaches the peak (0: it shrinks with the
    scan across the array, as in versions 1-4 of docs/results.md)."""
    grow_slower: bool = True
    """The grown scan across the array turns slower by its growth, so that its set-point moves
    no faster than the ungrown scan's (False: at the same rate, as in session 20's versions: the
    probe, sliding at most ~25 mm/s under the 15 N lateral bound, then swings ±8-9 mm however
    far the set-point swings)."""

    def __post_init__(self) -> None:
        bounds = (("gain_n_per_m", 0, 1e5), ("period_s", 0, 60), ("step_fraction", 0, 1), ("temperature", 0, 10),
                  ("max_speed_mm_s", 0, 200), ("max_radius_mm", 0, 200), ("similarity_goal", 0, 1),
                  ("still_speed_mm_s", 0, 100), ("still_window_s", 0, 20), ("seen_similarity", 0, 1), ("grow_s", 0, 60))
        for name, lo, hi in bounds:
            check_number("SearchConfig", name, getattr(self, name), lo, hi, open_low=True)
        check_number("SearchConfig", "similarity_floor", self.similarity_floor, 0, self.similarity_goal, open_high=True)
        check_number("SearchConfig", "min_amplitude", self.min_amplitude, 0, 1)
        check_number("SearchConfig", "keep_along", self.keep_along, 0, 1)
        check_number("SearchConfig", "max_growth", self.max_growth, 1, 10)
        for name in ("hold_press", "grow_slower"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"SearchConfig.{name} must be True or False, got {getattr(self, name)!r}")
        a = self.amplitude_mm
        if not (isinstance(a, (tuple, list)) and len(a) == 2):
            raise ValueError(f"SearchConfig.amplitude_mm must be two half widths (mm, x and y), got {a!r}")
        for value in a:
            check_number("SearchConfig", "amplitude_mm", value, 0, 50, open_low=True)


class USSearch(Assist):
    """The search as an assist: the policy's F2D action with its lateral command replaced by
    the search's while it searches (see the module). Deterministic: no randomness."""

    name = "us_search"
    config_class = SearchConfig
    info_keys = ("in_contact", "time_s", "probe_position", "us_similarity")

    def restart(self) -> None:
        c = self.config
        self.dt = 1.0 / self.agent_hz
        self._window_len = max(3, int(round(c.period_s * self.agent_hz)))
        self._gate = StillGate(c.still_speed_mm_s, c.still_window_s)
        self.centre: np.ndarray | None = None
        """Where the scan is centred (m, world x and y); None while not searching."""
        self._origin = np.zeros(2)
        self._t0 = 0.0
        self._seen_t = 0.0  # when a view last rose above the plateau (or the search began)
        self._phase_y, self._t_phase = 0.0, 0.0  # the scan's phase across the array, and when it was last advanced
        self._press: float | None = None  # the policy's normal command when the search began
        self._window: deque[tuple[np.ndarray, float]] = deque(maxlen=self._window_len)
        self._recent: deque[float] = deque(maxlen=max(1, int(round(1.0 / self.dt))))

    @property
    def searching(self) -> bool:
        """Whether the search holds the lateral command now."""
        return self.centre is not None

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        t = float(info["time_s"])
        if not info["in_contact"]:
            if self.searching:
                self.restart()
            return action
        xy = np.asarray(info["probe_position"], dtype=float)[:2]
        if not self.searching:
            if not self._gate(info, "the US search"):
                return action
            self.centre, self._origin, self._t0, self._seen_t, self._t_phase = xy.copy(), xy.copy(), t, t, t
            self._press = float(np.asarray(action, dtype=float)[2])
        similarity = float(info["us_similarity"])
        self._window.append((xy, similarity))
        self._recent.append(similarity)
        if np.mean(list(self._recent)[-3:]) >= self.config.seen_similarity:
            self._seen_t = t
        if len(self._window) == self._window_len:
            self._move_centre()
        self._advance_phase(t)
        out = np.array(action, dtype=np.float32)
        if self.config.hold_press:
            out[2] = self._press
        out[:2] = self.config.gain_n_per_m * (self.set_point(t) - xy) / self.force_scale
        return np.clip(out, -self.bound, self.bound, out=out)

    def _move_centre(self) -> None:
        """Move the centre towards the similarity-weighted mean position of the window."""
        c = self.config
        positions = np.array([p for p, _ in self._window])
        s = np.convolve([v for _, v in self._window], np.ones(3) / 3.0, mode="same")
        w = np.exp((s - s.max()) / c.temperature)
        step = c.step_fraction * (w @ positions / w.sum() - self.centre)
        top = 1e-3 * c.max_speed_mm_s * self.dt
        n = float(np.linalg.norm(step))
        if n > top:
            step *= top / n
        away = self.centre + step - self._origin
        r, rmax = float(np.linalg.norm(away)), 1e-3 * c.max_radius_mm
        self.centre = self._origin + (away * rmax / r if r > rmax else away)

    def amplitude(self) -> float:
        """Fraction of the full scan at this step, from the mean similarity of the last second."""
        c = self.config
        recent = float(np.mean(self._recent)) if self._recent else 0.0
        return float(np.clip((c.similarity_goal - recent) / (c.similarity_goal - c.similarity_floor), c.min_amplitude, 1.0))

    def growth(self, t: float) -> float:
        """How many times its size the scan across the array is at time `t` (1 after a view above the plateau)."""
        c = self.config
        return min(c.max_growth, 1.0 + (t - self._seen_t) / c.grow_s)

    def _advance_phase(self, t: float) -> None:
        """Advance the scan's phase across the array to time `t`: two turns per `period_s`,
        divided by the growth with `grow_slower`."""
        rate = 4.0 * math.pi / self.config.period_s
        if self.config.grow_slower:
            self._phase_y += rate * (t - self._t_phase) / self.growth(t)
        else:  # twice the phase along the array, as computed before grow_slower
            self._phase_y = 2.0 * (2.0 * math.pi * (t - self._t0) / self.config.period_s)
        self._t_phase = t

    def reached_goal(self) -> bool:
        """Whether a view of the window (the mean of three steps) reached `similarity_goal`."""
        s = [v for _, v in self._window]
        return len(s) >= 3 and float(np.convolve(s, np.ones(3) / 3.0, mode="valid").max()) >= self.config.similarity_goal

    def set_point(self, t: float) -> np.ndarray:
        """The scan's lateral set-point (m, world x and y) at time `t` while searching (across the
        array at the phase of the last step)."""
        c = self.config
        amp = self.amplitude()
        along = amp if self.reached_goal() else max(amp, c.keep_along)
        phase = 2.0 * math.pi * (t - self._t0) / c.period_s
        scan = np.array([c.amplitude_mm[0] * along * math.sin(phase), self.growth(t) * c.amplitude_mm[1] * amp * math.sin(self._phase_y)])
        return self.centre + 1e-3 * scan
