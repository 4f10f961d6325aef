"""Session 22's tuning of the eased press: successes (and force-limit stops) per variant, phantom,
condition and block of 30 seeds, and pooled per variant over the blocks it ran, from episodes.csv.
The variants: none (the shipped ensemble); prototypes in cell.py: comply / hold (while the camera
is occluded, the true occlusion flag: no lateral command in contact / the last sighted one), damp
(lateral × 0.3 while the last three similarities average ≥ 0.6), ease (press × 0.5 while the
lateral command's norm is above 0.8), stuck (that, while the probe also moved under 10 mm/s over
the last 5 contact steps), ffG (after the eased press was decided: the probe's own velocity in
contact fed forward, G × 500 N·s/m, the admittance's lateral damping); the module sonobot.agents.ease in cellm.py: e05 (EaseConfig's defaults),
e00 (window_s 0.1), e03 (factor 0.3). Run from the repository root:
python results/ease_s22/tuning/summary.py"""

import collections
import csv
from pathlib import Path

rows = list(csv.DictReader(open(Path(__file__).resolve().parent / "episodes.csv")))
blocks, pooled = collections.defaultdict(lambda: [0, 0, 0]), collections.defaultdict(lambda: [0, 0, 0])
for r in rows:
    for table, key in ((blocks, (r["label"], r["phantom"], r["condition"], r["block"])), (pooled, (r["label"], r["phantom"], r["condition"]))):
        table[key][0] += r["success"] == "True"
        table[key][1] += 1
        table[key][2] += r["safety_violation"] == "force_limit"
print("| variant | phantom | condition | seeds | imaged | force-limit stops |\n|---|---|---|---|---|---|")
for (label, phantom, cond, block), (ok, n, fl) in sorted(blocks.items()):
    print(f"| {label} | {phantom} | {cond} | {block}-{int(block) + n - 1} | {ok}/{n} | {fl} |")
print("\n| variant | phantom | condition | imaged | force-limit stops |\n|---|---|---|---|---|")
for (label, phantom, cond), (ok, n, fl) in sorted(pooled.items()):
    print(f"| {label} | {phantom} | {cond} | {ok}/{n} ({100 * ok / n:.1f}%) | {fl} |")
