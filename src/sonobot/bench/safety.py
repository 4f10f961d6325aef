"""``sonobot bench safety``: the force limit under random actions (issue 49).

Drives the env (F2D) with random actions, one fresh draw per agent step from a generator
seeded per episode: "uniform" (every axis in [-15, 15] N) and "pressing" (x and y in
[-15, 15] N, z in [-15, 0] N: always into the surface), each without and with pushes
(``interference="push"``). Per case it reports the episodes, the peak F/T force
magnitude over every control cycle (``force_peak``), the steps with a cycle above the
limit, flagged (``info["safety_violation"]`` set) and unflagged, the safety trips by
reason, the control cycles until the force is back under the limit after each excursion
above it (the env is stepped on after a trip, the retraction latched, until it is), and
the exceptions and non-finite values met. Seeds: episode k of a case is reset with
``seed + k`` and draws its actions from ``numpy.random.default_rng(seed + k)``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from sonobot.utils.timing import check_writable, machine, write_json

CASES: dict[str, tuple[str, str]] = {
    "pressing": ("pressing", "none"),
    "pressing_push": ("pressing", "push"),
    "uniform": ("uniform", "none"),
    "uniform_push": ("uniform", "push"),
}
"""Case name -> (action kind, interference)."""
MAX_FORCE = 15.0
"""Action bound (N) per axis."""
RECOVERY_STEPS = 5
"""Most agent steps the env is stepped on after a trip while the force stays above the limit."""


def random_action(kind: str, rng: np.random.Generator) -> np.ndarray:
    """One random action (N, world frame) of `kind`: "uniform" or "pressing" (z <= 0: into the surface)."""
    a = rng.uniform(-MAX_FORCE, MAX_FORCE, 3)
    if kind == "pressing":
        a[2] = -abs(a[2])
    elif kind != "uniform":
        raise ValueError(f"action kind must be 'uniform' or 'pressing', got {kind!r}")
    return a.astype(np.float32)


def _finite(obs, reward, info) -> bool:
    """Whether the observation, reward and every numeric info value are finite."""
    values = [np.asarray(obs, dtype=float).ravel(), np.asarray([reward], dtype=float)]
    for v in info.values():
        if isinstance(v, (int, float, np.ndarray, np.generic)) and not isinstance(v, bool):
            values.append(np.asarray(v, dtype=float).ravel())
        elif isinstance(v, dict):
            values.extend(np.asarray([x], dtype=float) for x in v.values() if isinstance(x, (int, float)))
    return all(np.isfinite(x).all() for x in values)


class _Excursions:
    """Runs of consecutive control cycles above the limit, across agent steps."""

    def __init__(self, limit: float) -> None:
        self.limit = limit
        self.lengths: list[int] = []
        self.run = 0

    def feed(self, forces: list[float]) -> None:
        for f in forces:
            if f > self.limit:
                self.run += 1
            elif self.run:
                self.lengths.append(self.run)
                self.run = 0


def new_stats() -> dict:
    """Empty counters for :func:`run_episode` to add to."""
    return {"steps": 0, "steps_over_limit": 0, "flagged": 0, "unflagged": 0, "trips": {}, "non_finite": 0, "exceptions": 0,
            "not_back_under": 0, "excursion_cycles": [], "episode_peaks": [], "errors": []}


def run_episode(env, kind: str, seed: int, stats: dict) -> None:
    """One episode of random `kind` actions on `env` (reset with `seed`), added to `stats`."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    exc = _Excursions(env.unwrapped.arm.safety.config.force_limit)
    peak, done, extra = float(info["force_peak"]), False, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(random_action(kind, rng))
        report = env.unwrapped.arm.last_report
        stats["steps"] += 1
        peak = max(peak, float(info["force_peak"]))
        exc.feed(report.cycle_forces)
        if report.cycles_over_limit:
            stats["steps_over_limit"] += 1
            stats["flagged" if info["safety_violation"] else "unflagged"] += 1
        if report.safety_event:
            stats["trips"][report.safety_event] = stats["trips"].get(report.safety_event, 0) + 1
        if not _finite(obs, reward, info):
            stats["non_finite"] += 1
        if not done and (terminated or truncated):
            done = True
        if done:
            # stepped on after the end only while a trip's excursion above the limit lasts
            if not (terminated and exc.run and extra < RECOVERY_STEPS):
                break
            extra += 1
    if exc.run:
        stats["not_back_under"] += 1
    stats["excursion_cycles"].extend(exc.lengths)
    stats["episode_peaks"].append(peak)


def run_case(name: str, episodes: int, seed: int, env_options: dict) -> dict:
    """The figures of case `name` (a key of CASES) over `episodes` seeded episodes."""
    from sonobot.control.safety import SafetyConfig
    from sonobot.env.scan_env import UltrasoundScanEnv

    kind, interference = CASES[name]
    env = UltrasoundScanEnv(interference=interference, **env_options)
    stats = new_stats()
    t0 = time.perf_counter()
    for k in range(episodes):
        try:
            run_episode(env, kind, seed + k, stats)
        except Exception as exc:  # counted, not raised: the bench reports every failure
            stats["exceptions"] += 1
            if len(stats["errors"]) < 5:
                stats["errors"].append(f"episode seed {seed + k}: {type(exc).__name__}: {exc}")
            env.close()
            env = UltrasoundScanEnv(interference=interference, **env_options)
    env.close()
    peaks, runs = np.array(stats.pop("episode_peaks") or [0.0]), stats.pop("excursion_cycles")
    return {"episodes": episodes, "action": kind, "interference": interference, **stats,
            "peak_force_n": round(float(peaks.max()), 3), "episode_peak_p50_n": round(float(np.percentile(peaks, 50)), 3),
            "episode_peak_p99_n": round(float(np.percentile(peaks, 99)), 3),
            "episodes_above_limit": int((peaks > SafetyConfig().force_limit).sum()),
            "excursions": len(runs), "back_under_cycles_max": max(runs, default=0),
            "back_under_cycles_mean": round(float(np.mean(runs)), 2) if runs else 0.0,
            "wall_s": round(time.perf_counter() - t0, 1)}


def add_arguments(parser) -> None:
    parser.add_argument("--episodes", type=int, default=100, help="episodes per case (default 100)")
    parser.add_argument("--cases", nargs="+", choices=sorted(CASES), default=list(CASES), help="cases to run (default: all four)")
    parser.add_argument("--seed", type=int, default=0, help="episode k of a case is seeded seed + k (default 0)")
    parser.add_argument("--image-size", type=int, default=16, help="camera image side (px; the bench does not read it; default 16)")
    parser.add_argument("--episode-seconds", type=float, default=10.0, help="time limit of an episode (s of simulated time; default 10)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the figures to FILE as JSON")


def run(args) -> int:
    if int(args.episodes) < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    check_writable(args.json, "--json")
    options = {"image_size": args.image_size, "max_episode_seconds": args.episode_seconds}
    from sonobot.env.scan_env import ScanConfig

    ScanConfig(**options)  # refuse bad options before the first episode
    from sonobot.control.safety import SafetyConfig

    limit = SafetyConfig().force_limit
    results = {}
    for name in args.cases:
        results[name] = res = run_case(name, int(args.episodes), int(args.seed), options)
        print(f"{name:14s} {res['episodes']} episodes, {res['steps']} steps: peak {res['peak_force_n']:.1f} N "
              f"(limit {limit:g} N), steps above the limit {res['steps_over_limit']} (flagged {res['flagged']}, "
              f"unflagged {res['unflagged']}), trips {res['trips']}, back under in <= {res['back_under_cycles_max']} cycles "
              f"(not back {res['not_back_under']}), exceptions {res['exceptions']}, non-finite {res['non_finite']}, {res['wall_s']:.0f} s")
    write_json(args.json, {"bench": "safety", "force_limit_n": limit, "seed": int(args.seed), "episodes_per_case": int(args.episodes),
                           "env_options": options, "cases": results, "machine": machine()})
    return 0 if all(r["exceptions"] == 0 and r["non_finite"] == 0 and r["unflagged"] == 0 for r in results.values()) else 1
