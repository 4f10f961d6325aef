"""``sonobot ensemble``: one policy folder that acts with the mean action of several trained
checkpoints (or shipped policies) of one pipeline and SR model; every ``--policy`` takes it.
An ensemble given as a member adds its members: ``sonobot ensemble ensemble NEW --out DIR``
extends the shipped ensemble by NEW. ``--sweep-force N`` makes the ensemble sweep
(:mod:`sonobot.agents.sweep`): N newtons of lateral force turning once per ``--sweep-period``
seconds, added to its command while the probe touches; ``--sweep-still-speed V`` gates it on
the probe having moved less than V mm/s over the last ``--sweep-still-window`` seconds."""

from __future__ import annotations

import json

from sonobot.agents.policy import ENSEMBLE_FILE, write_ensemble
from sonobot.agents.sweep import SweepConfig


def add_arguments(parser) -> None:
    parser.add_argument("members", nargs="+", metavar="MEMBER",
                        help="checkpoint folders or shipped policy names (two or more); an ensemble adds its members")
    parser.add_argument("--out", required=True, help="the ensemble folder to write (must not exist)")
    parser.add_argument("--sweep-force", type=float, default=None, metavar="N",
                        help="sweep: N newtons of lateral force turning in a circle, added while the probe touches "
                             "(default: no sweep; a member's sweep is not carried over)")
    parser.add_argument("--sweep-period", type=float, default=None, metavar="S",
                        help=f"seconds per turn of the sweep (default {SweepConfig.period_s:g}; needs --sweep-force)")
    parser.add_argument("--sweep-still-speed", type=float, default=None, metavar="V",
                        help="sweep only while the probe has moved less than V mm/s over the window (default: always; needs --sweep-force)")
    parser.add_argument("--sweep-still-window", type=float, default=None, metavar="S",
                        help=f"window of --sweep-still-speed in seconds (default {SweepConfig.still_window_s:g})")


def run(args) -> int:
    options = {"period_s": args.sweep_period, "still_speed_mm_s": args.sweep_still_speed, "still_window_s": args.sweep_still_window}
    given = {k: v for k, v in options.items() if v is not None}
    if args.sweep_force is None and given:
        raise ValueError("--sweep-period and --sweep-still-* set up a sweep: give --sweep-force too")
    if args.sweep_still_window is not None and args.sweep_still_speed is None:
        raise ValueError("--sweep-still-window is the window of --sweep-still-speed: give that too")
    sweep = None if args.sweep_force is None else SweepConfig(force_n=args.sweep_force, **given)
    out = write_ensemble(args.out, args.members, sweep=sweep)
    members = json.loads((out / ENSEMBLE_FILE).read_text())["members"]  # what it wrote, without loading the models again
    how = f", sweeping {sweep.force_n:g} N every {sweep.period_s:g} s in contact" if sweep else ""
    if sweep and sweep.still_speed_mm_s is not None:
        how += f" while the probe moves less than {sweep.still_speed_mm_s:g} mm/s over {sweep.still_window_s:g} s"
    print(f"wrote the ensemble of {len(members)} policies to {out}{how}")
    return 0
