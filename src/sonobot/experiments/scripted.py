"""``sonobot experiment scripted``: the privileged controller's success per phantom and motion.

Upper bound for learned policies and proof that the task is reachable (issue 5): 100
seeded episodes per phantom, static and moving, success terminating the episode
(``--phantoms`` / ``--motions`` restrict the cases). Writes ``scripted.json`` and
``scripted.csv`` into ``--out-dir`` (default ``results/``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import gymnasium as gym

from sonobot.agents.train import add_force_frame_argument
from sonobot.baselines.scripted import BOOST_MODES, YAW_BLIND_MODES, PrivilegedController, ScriptedConfig
from sonobot.config import add_config_arguments, config_from_args
from sonobot.env.scan_env import ScanConfig
from sonobot.evaluation import evaluate, results_rows
from sonobot.utils.timing import machine, write_csv, write_json

PHANTOM_NAMES = ("phantom1", "phantom2", "phantom3", "spine")
MOTIONS = ("static", "moving")
_SCRIPTED = ScriptedConfig()


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment scripted`` (``force_frame``: see ``--force-frame``)."""

    episodes: int = 100
    """Episodes per phantom and motion."""
    phantoms: tuple[Literal[PHANTOM_NAMES], ...] = PHANTOM_NAMES
    """Phantoms to run."""
    motions: tuple[Literal[MOTIONS], ...] = MOTIONS
    """Motions to run."""
    press_force: float = _SCRIPTED.press_force
    """Normal force (N) the controller presses with before any image feedback."""
    max_press_boost: float = _SCRIPTED.max_press_boost
    """Largest extra imaging force (N) of the controller's image feedback; 0 turns the feedback off (the controller before issue 5's fix)."""
    boost_mode: Literal[BOOST_MODES] = _SCRIPTED.boost_mode
    """Form of the image feedback (see ScriptedConfig.boost_mode)."""
    recover_force: float | None = _SCRIPTED.recover_force
    """Light normal force (N) to slide back with when the probe touches far from the target (ScriptedConfig.recover_force; none: the imaging force everywhere)."""
    aim_offset_mm: tuple[float, float] = (0.0, 0.0)
    """Steer to the true target plus this lateral offset (mm, world x and y): a controller that misjudges the target by a fixed amount (ScriptedConfig.aim_offset)."""
    yaw_blind: Literal[YAW_BLIND_MODES] = _SCRIPTED.yaw_blind
    """Steer to where the target would lie at phantom yaw 0: never, always, or only where no camera can see the yaw (unseen: the dome); see ScriptedConfig.yaw_blind."""
    sweep_mm: float = 0.0
    """Half width (mm) of a search along the target's arc while blind to the yaw (ScriptedConfig.sweep_amplitude; 0: none)."""
    sweep_lead_mm: float = 1000 * _SCRIPTED.sweep_lead
    """How far ahead (mm) the search steers."""
    yaw_range_deg: float = ScanConfig().yaw_range_deg
    """Phantom yaw drawn in +- this many degrees per episode (ScanConfig.yaw_range_deg); 0 keeps every other draw the same."""
    interference: Literal["none", "occlusion"] = "none"
    """Camera occlusion in every episode (the env's interference)."""
    camera_blind: bool = False
    """Hold the target where it was last seen while the camera is occluded (ScriptedConfig.camera_blind)."""
    seed: int = 0
    """Seed of the first episode."""
    out_dir: str = "results"
    """Folder to write scripted.json and scripted.csv into."""


def add_arguments(parser) -> None:
    add_force_frame_argument(parser)
    add_config_arguments(parser, Config)


def run(args) -> int:
    import sonobot.env  # noqa: F401

    config_from_args(args, Config)
    cfg = ScriptedConfig(press_force=args.press_force, max_press_boost=args.max_press_boost, boost_mode=args.boost_mode,
                         recover_force=args.recover_force, aim_offset=tuple(v / 1000.0 for v in args.aim_offset_mm),
                         yaw_blind=args.yaw_blind, sweep_amplitude=args.sweep_mm / 1000.0,
                         sweep_lead=args.sweep_lead_mm / 1000.0, camera_blind=args.camera_blind)  # refuses bad values first
    ScanConfig(yaw_range_deg=args.yaw_range_deg)
    if args.camera_blind and args.interference == "none":
        raise ValueError("--camera-blind acts while the camera is occluded: give --interference occlusion too")
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary, rows = {}, []
    t0 = time.perf_counter()
    for phantom in args.phantoms:
        for motion in args.motions:
            env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, motion=motion, terminate_on_success=True,
                           yaw_range_deg=args.yaw_range_deg, interference=args.interference, force_frame=args.force_frame)
            ctrl = PrivilegedController(env.unwrapped, cfg)
            s, res = evaluate(env, lambda obs, info: ctrl.act(info), args.episodes, args.seed, desc=f"{phantom}/{motion}")
            env.close()
            summary[f"{phantom}/{motion}"] = s
            rows += [{"phantom_case": phantom, "motion": motion, **r} for r in results_rows(res)]
            print(f"{phantom:<9} {motion:<7} success {100 * s['success_rate']:5.1f}%  efficiency {s['efficiency_mean']}  "
                  f"time {s['time_to_image_s']} s  force {s['force_mean']} ± {s['force_std']} N  violations {s['safety_violations']}")
    summary["seed"] = args.seed
    summary.update(max_press_boost=cfg.max_press_boost, boost_mode=cfg.boost_mode, press_force=cfg.press_force, recover_force=cfg.recover_force,
                   aim_offset_mm=list(args.aim_offset_mm), yaw_blind=cfg.yaw_blind, yaw_range_deg=args.yaw_range_deg,
                   sweep_mm=args.sweep_mm, sweep_lead_mm=args.sweep_lead_mm, interference=args.interference,
                   camera_blind=cfg.camera_blind, force_frame=args.force_frame)
    summary["wall_s"] = round(time.perf_counter() - t0, 1)
    summary["machine"] = machine()
    write_json(out / "scripted.json", summary)
    write_csv(out / "scripted.csv", rows)
    print(f"wrote {out / 'scripted.json'} and {out / 'scripted.csv'}")
    return 0
