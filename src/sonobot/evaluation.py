"""Seeded evaluation episodes and the paper's figures: success rate, efficiency index,
time to image, force while imaging, safety violations (Section III-A/B).

The evaluation is the referee's side: besides the sensor part of the env's info it reads
``info["privileged"]`` (the phantom's yaw, the distance to the true target at the reset) and
the world's true poses for its figures; what it hands the policy is the env's info as is."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np
from tqdm import tqdm

Policy = Callable[[object, dict], np.ndarray]
"""``act(observation, info) -> action``."""


@dataclass
class EpisodeResult:
    """One evaluation episode."""

    seed: int
    """Reset seed of the episode."""
    success: bool
    """A stable image of the target was obtained before the episode ended."""
    time_to_image_s: float
    """Simulated time (s) of the first success; nan without success."""
    efficiency: float
    """Straight-line initial distance / probe path length until the first success (paper's
    efficiency index, <= 1); nan without success."""
    force_mean: float
    """Mean normal force (N) over the imaging phase (steps with a coupled US image and the force
    in the safe band, see SuccessConfig); nan if none."""
    force_std: float
    """Std of the normal force (N) over the imaging phase; nan if none."""
    safety_violation: str | None
    """The safety stop that ended the episode, if any."""
    phantom: str
    """Phantom of the episode."""
    steps: int
    """Agent steps taken."""
    final_probe_x_mm: float = float("nan")
    """Probe face centre at the last step, x in the phantom frame (mm; the footprint centre is 0)."""
    final_probe_y_mm: float = float("nan")
    """Probe face centre at the last step, y in the phantom frame (mm)."""
    final_offset_mm: float = float("nan")
    """Lateral (x-y) distance from the probe face centre to the target surface point at the last step (mm)."""
    phantom_yaw_deg: float = float("nan")
    """The phantom's yaw (degrees) at the reset."""
    touchdown_offset_mm: float = float("nan")
    """Lateral (x-y) distance from the probe face centre to the target surface point at the first step
    with a US image (mm; nan if the probe never coupled): how far from the target the probe first
    touches the phantom, i.e. how much of its path it slides in contact."""


YAW_SPLIT_DEG = 10.0
"""|yaw| (degrees) at which :func:`success_by_yaw` splits the episodes (half of the ±20° the
phantoms are placed with)."""


def success_by_yaw(results: list[dict]) -> dict[str, float | int | None]:
    """Success rate of episodes (rows as ``asdict(EpisodeResult)``) with the phantom's |yaw|
    below and from :data:`YAW_SPLIT_DEG`, and their counts; rows without a yaw are skipped."""
    yaw = np.array([abs(r.get("phantom_yaw_deg", float("nan"))) for r in results], dtype=float)
    ok = np.array([bool(r["success"]) for r in results])
    out: dict[str, float | int | None] = {}
    for name, rows in (("small_yaw", yaw < YAW_SPLIT_DEG), ("large_yaw", yaw >= YAW_SPLIT_DEG)):
        out[f"{name}_episodes"] = int(rows.sum())
        out[f"{name}_success_rate"] = round(float(ok[rows].mean()), 4) if rows.any() else None
    return out


def run_episode(env, act: Policy, seed: int) -> EpisodeResult:
    """Run one episode from ``env.reset(seed=seed)`` to termination or truncation."""
    obs, info = env.reset(seed=seed)
    yaw = float(np.degrees(info["privileged"]["phantom_pose"][2]))
    world = env.unwrapped.world
    forces, violation, t_success, eff, touchdown = [], None, float("nan"), float("nan"), float("nan")
    steps, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(act(obs, info))
        steps += 1
        done = terminated or truncated
        if info["us_coupled"] and np.isnan(touchdown):
            touchdown = _probe_and_offset_mm(world)[1]
        if info["contact_ok"]:
            forces.append(info["normal_force"])
        if info["is_success"] and np.isnan(t_success):
            t_success = info["time_s"]
            eff = info["privileged"]["initial_distance"] / max(info["path_length"], 1e-9)
        violation = violation or info["safety_violation"]
    f = np.asarray(forces)
    probe, offset = _probe_and_offset_mm(world)
    return EpisodeResult(
        seed=seed,
        success=not np.isnan(t_success),
        time_to_image_s=t_success,
        efficiency=min(eff, 1.0) if not np.isnan(eff) else eff,
        force_mean=float(f.mean()) if f.size else float("nan"),
        force_std=float(f.std()) if f.size else float("nan"),
        safety_violation=violation,
        phantom=world.phantom.name,
        steps=steps,
        final_probe_x_mm=round(float(probe[0]), 2),
        final_probe_y_mm=round(float(probe[1]), 2),
        final_offset_mm=round(offset, 2),
        phantom_yaw_deg=round(yaw, 3),
        touchdown_offset_mm=round(touchdown, 2),
    )


def _probe_and_offset_mm(world) -> tuple[np.ndarray, float]:
    """The probe face centre in the phantom frame (mm) now, and its lateral (x-y) distance (mm) to the
    target surface point."""
    probe = world.probe_in_phantom()[:3, 3] * 1e3
    target = np.asarray(world.phantom.target_surface_point, float) * 1e3
    return probe, float(np.hypot(*(probe[:2] - target[:2])))


def evaluate(env, act: Policy, episodes: int, seed: int, progress: bool = True, desc: str = "evaluate",
             runner: Callable | None = None) -> tuple[dict, list[EpisodeResult]]:
    """`episodes` seeded episodes (seeds seed, seed+1, ...); the summary the CLI writes. `runner`
    (``runner(seeds, progress, desc) -> results``, e.g. :func:`sonobot.distributed.map_episodes`
    with its recipe and workers bound) runs the episodes elsewhere instead: env and act are then unused."""
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if runner is not None:
        results = runner(list(range(seed, seed + episodes)), progress, desc)
    else:
        results = [run_episode(env, act, seed + k) for k in tqdm(range(episodes), desc=desc, disable=not progress, leave=False)]
    return summarize(results), results


def summarize(results: list[EpisodeResult]) -> dict:
    """success_rate, efficiency_mean/std, time_to_image_s, force_mean/std, safety_violations,
    miss_offset_mm (median lateral probe-target distance at the end of the failed episodes),
    touchdown_offset_mm (median lateral probe-target distance at the first US image), episodes."""
    ok = [r for r in results if r.success]
    eff = np.array([r.efficiency for r in ok])
    tti = np.array([r.time_to_image_s for r in ok])
    fm = np.array([r.force_mean for r in results if not np.isnan(r.force_mean)])
    fs = np.array([r.force_std for r in results if not np.isnan(r.force_std)])
    miss = np.array([r.final_offset_mm for r in results if not r.success and not np.isnan(r.final_offset_mm)])
    touchdown = np.array([r.touchdown_offset_mm for r in results if not np.isnan(r.touchdown_offset_mm)])

    def stat(a: np.ndarray, fn) -> float | None:
        return round(float(fn(a)), 4) if a.size else None

    return {
        "success_rate": round(len(ok) / len(results), 4),
        "efficiency_mean": stat(eff, np.mean),
        "efficiency_std": stat(eff, np.std),
        "time_to_image_s": stat(tti, np.mean),
        "time_to_image_max_s": stat(tti, np.max),
        "force_mean": stat(fm, np.mean),
        "force_std": stat(fs, np.mean),
        "safety_violations": sum(r.safety_violation is not None for r in results),
        "miss_offset_mm": stat(miss, np.median),
        "touchdown_offset_mm": stat(touchdown, np.median),
        "episodes": len(results),
    }


def results_rows(results: list[EpisodeResult]) -> list[dict]:
    """Episode results as CSV rows."""
    return [asdict(r) for r in results]
