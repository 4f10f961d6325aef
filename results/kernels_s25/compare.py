"""python results/kernels_s25/compare.py : how many of the episodes that run.sh ran again part from session 24's
(results/motion_s24/centred/seed5000), per cell, with this CPU's own kernels and with the AVX2 ones: those with any
recorded figure other (the last digit counts), and those with another outcome or number of steps."""
import csv
import json
from pathlib import Path

here = Path(__file__).parent
ref_path = here.parent / "motion_s24" / "centred" / "seed5000" / "robustness_episodes.csv"
FIELDS = ("success", "steps", "final_offset_mm", "time_to_image_s", "force_mean")


def episodes(path):
    return {(r["phantom"], r["condition"], r["seed"]): r for r in csv.DictReader(open(path))}


ref = episodes(ref_path)
runs = {name: episodes(here / name / "robustness_episodes.csv") for name in ("native", "pinned", "pinned_static")}
print("| kernels | what chose them | cell | episodes | any figure differs | another outcome or length | success (session 24's) |")
print("|---|---|---|---|---|---|---|")
for name, eps in runs.items():
    k = json.loads((here / name / "robustness.json").read_text())["machine"]["kernels"]
    chose = f"OpenBLAS {'/'.join(k['openblas'])}, oneDNN {k['ONEDNN_MAX_CPU_ISA'] or 'its own'}"
    for cell in sorted({key[:2] for key in eps}):
        keys = [key for key in eps if key[:2] == cell]
        differ = sum(any(eps[key][f] != ref[key][f] for f in FIELDS) for key in keys)
        parted = sum(any(eps[key][f] != ref[key][f] for f in ("success", "steps")) for key in keys)
        ok, ok_ref = (sum(d[key]["success"] == "True" for key in keys) for d in (eps, ref))
        print(f"| {name} | {chose} | {cell[0]} {cell[1]} | {len(keys)} | {differ} | {parted} | {ok} ({ok_ref}) |")
