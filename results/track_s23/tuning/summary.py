"""python results/track_s23/tuning/summary.py : every tuning block of session 23 (runs/track_s23 or the
committed episodes.csv) and the totals per mode and cell."""
import csv, glob, json, os, re
from collections import defaultdict
here = os.path.dirname(os.path.abspath(__file__))
rows = []
files = sorted(glob.glob("runs/track_s23/*.json"))
if files:
    for f in files:
        tag, phantom, cond, seed0 = re.match(r".*/(.+)_(phantom\d|spine)_(.+)_(\d+)\.json", f).groups()
        for r in json.load(open(f)):
            rows.append({"mode": tag, "phantom": phantom, "condition": cond, "block": int(seed0), "seed": r["seed"],
                         "success": int(r["success"]), "safety_violation": r["safety_violation"] or "", "steps": r["steps"],
                         "final_offset_mm": r["final_offset_mm"]})
else:
    rows = list(csv.DictReader(open(os.path.join(here, "episodes.csv"))))
for version, seed0 in ((v, s) for v in (1, 2) for s in (9000, 9030)):  # batches 6 and 7: the module's versions 1 and 2
    f = f"runs/track_s23/robustness_v{version}_{seed0}/robustness_episodes.csv"
    if os.path.exists(f) and files:
        for r in csv.DictReader(open(f)):
            rows.append({"mode": f"module v{version} (batch {5 + version})", "phantom": r["phantom"], "condition": r["condition"], "block": seed0,
                         "seed": int(r["seed"]), "success": int(r["success"] == "True"), "safety_violation": r["safety_violation"],
                         "steps": int(r["steps"]), "final_offset_mm": float(r["final_offset_mm"])})
if files:
    with open(os.path.join(here, "episodes.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0])); w.writeheader(); w.writerows(rows)
tot = defaultdict(lambda: [0, 0])
for r in rows:
    t = tot[(r["phantom"], r["condition"], r["mode"])]; t[0] += int(r["success"]); t[1] += 1
for (p, c, m), (k, n) in sorted(tot.items()):
    print(f"{p:<9} {c:<20} {m:<28} {k:3d} / {n}")
