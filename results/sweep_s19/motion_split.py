"""Session 19: Table I by the phantom's motion, for results/sweep_s19/compare.py and compare_still.py."""

import collections
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import lead, pooled  # noqa: E402

MOTIONS = {"static phantom (static, interference-static)": ("static", "interference-static"),
           "moving phantom (moved, interference-moved)": ("moved", "interference-moved")}


def episodes(folder, seed):
    """Success and failure kind of each episode (method ours) of a seed set, by (phantom, condition, seed)."""
    rows = csv.DictReader(open(Path(folder) / f"seed{seed}" / "robustness_episodes.csv"))
    return {(r["phantom"], r["condition"], r["seed"]): "imaged" if r["success"] == "True" else r["safety_violation"]
            or ("time-out within 10 mm" if float(r["final_offset_mm"]) <= 10.0 else "time-out farther off")
            for r in rows if r["method"] == "ours"}


def print_motion_split(plain, swept, plain_folders, swept_folders, seeds, name_swept="with the sweep", subject="the sweep", name_plain="ensemble"):
    """Pooled success by the phantom's motion of the Table I cells `plain` and `swept` (by seed
    set), and the episodes that the sweep turned either way (the episode CSVs in the folders,
    by seed set, of each). `name_swept`, `subject`, `name_plain`: what the lines call the second, what it did, and the first."""
    pairs = [(episodes(plain_folders[seed], seed), episodes(swept_folders[seed], seed)) for seed in seeds]
    for name, conds in MOTIONS.items():
        mine = [{c: v for c, v in t.items() if c.split("/")[1] in conds} for t in swept.values()]
        theirs = [{c: v for c, v in t.items() if c.split("/")[1] in conds} for t in plain.values()]
        ahead, se = lead(mine, theirs)
        changed = collections.Counter()
        for a, b in pairs:
            for key in a:
                if key[1] in conds and (a[key] == "imaged") != (b[key] == "imaged"):
                    changed["gained" if b[key] == "imaged" else f"lost ({b[key]})"] += 1
        at90 = [sum(v >= 0.9 - 1e-9 for t in tables for v in t.values()) for tables in (theirs, mine)]
        print(f"- {name}, {30 * sum(map(len, mine))} episodes each: {name_plain} {pooled(*theirs):.1f}%, {name_swept} {pooled(*mine):.1f}%, "
              f"lead {ahead:+.1f} points (standard error {se:.1f}); cell-runs >= 90%: {at90[0]} and {at90[1]} of "
              f"{sum(map(len, mine))}; episodes {subject} " + ", ".join(f"{k} {v}" for k, v in sorted(changed.items())))
