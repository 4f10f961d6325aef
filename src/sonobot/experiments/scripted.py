"""``sonobot experiment scripted``: the privileged controller's success per phantom and motion.

Upper bound for learned policies and proof that the task is reachable (issue 5): 100
seeded episodes per phantom, static and moving, success terminating the episode
(``--phantoms`` / ``--motions`` restrict the cases). Writes ``scripted.json`` and
``scripted.csv`` into ``--out-dir`` (default ``results/``).
"""

from __future__ import annotations

import time
from pathlib import Path

import gymnasium as gym

from sonobot.agents.train import add_force_frame_argument
from sonobot.baselines.scripted import BOOST_MODES, YAW_BLIND_MODES, PrivilegedController, ScriptedConfig
from sonobot.env.scan_env import ScanConfig
from sonobot.evaluation import evaluate, results_rows
from sonobot.utils.timing import machine, write_csv, write_json

PHANTOM_NAMES = ("phantom1", "phantom2", "phantom3", "spine")
MOTIONS = ("static", "moving")


def add_arguments(parser) -> None:
    parser.add_argument("--episodes", type=int, default=100, help="episodes per phantom and motion")
    parser.add_argument("--phantoms", nargs="+", choices=PHANTOM_NAMES, default=list(PHANTOM_NAMES), help="phantoms to run (default: all)")
    parser.add_argument("--motions", nargs="+", choices=MOTIONS, default=list(MOTIONS), help="motions to run (default: all)")
    parser.add_argument("--max-press-boost", type=float, default=ScriptedConfig().max_press_boost,
                        help="largest extra imaging force (N) of the controller's image feedback; 0 turns the feedback off "
                             f"(the controller before issue 5's fix; default {ScriptedConfig().max_press_boost})")
    parser.add_argument("--press-force", type=float, default=ScriptedConfig().press_force,
                        help=f"normal force (N) the controller presses with before any image feedback (default {ScriptedConfig().press_force})")
    parser.add_argument("--boost-mode", choices=BOOST_MODES, default=ScriptedConfig().boost_mode,
                        help="form of the image feedback (see ScriptedConfig.boost_mode; default integral)")
    parser.add_argument("--recover-force", type=float, default=ScriptedConfig().recover_force,
                        help="light normal force (N) to slide back with when the probe touches far from the target "
                             "(see ScriptedConfig.recover_force; default: none, the imaging force everywhere)")
    parser.add_argument("--aim-offset-mm", type=float, nargs=2, default=(0.0, 0.0), metavar=("DX", "DY"),
                        help="steer to the true target plus this lateral offset (mm, world x and y): a controller that misjudges "
                             "the target by a fixed amount (see ScriptedConfig.aim_offset; default 0 0)")
    parser.add_argument("--yaw-blind", choices=YAW_BLIND_MODES, default=ScriptedConfig().yaw_blind,
                        help="steer to where the target would lie at phantom yaw 0: never (default), always, or only where no camera "
                             "can see the yaw (unseen: the dome); see ScriptedConfig.yaw_blind")
    parser.add_argument("--sweep-mm", type=float, default=0.0,
                        help="half width (mm) of a search along the target's arc while blind to the yaw (see ScriptedConfig.sweep_amplitude; "
                             "default 0: none)")
    parser.add_argument("--sweep-lead-mm", type=float, default=1000 * ScriptedConfig().sweep_lead,
                        help=f"how far ahead (mm) the search steers (default {1000 * ScriptedConfig().sweep_lead:g}: 3 mm/s)")
    add_yaw_range_argument(parser)
    add_force_frame_argument(parser)
    parser.add_argument("--interference", default="none", choices=("none", "occlusion"),
                        help="camera occlusion in every episode (the env's interference; default none)")
    parser.add_argument("--camera-blind", action="store_true",
                        help="hold the target where it was last seen while the camera is occluded (ScriptedConfig.camera_blind)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--out-dir", default="results", help="output folder")


def add_yaw_range_argument(parser) -> None:
    """``--yaw-range-deg``: the env's ``yaw_range_deg`` (shared by the evaluation experiments)."""
    parser.add_argument("--yaw-range-deg", type=float, default=ScanConfig().yaw_range_deg,
                        help="phantom yaw drawn in ± this many degrees per episode (ScanConfig.yaw_range_deg; "
                             f"default {ScanConfig().yaw_range_deg}); 0 keeps every other draw the same")


def run(args) -> int:
    import sonobot.env  # noqa: F401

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
