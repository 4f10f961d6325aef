"""python results/kernels_s25/compare.py : how many of the episodes that run.sh ran again part from session 24's
(results/motion_s24/centred/seed5000), per cell, with this CPU's own kernels and with the AVX2 ones: those with any
recorded figure other (the last digit counts), and those with another outcome or number of steps.

python results/kernels_s25/compare.py seeds DIR LABEL : the seeds of DIR's episodes (a robustness --out-dir) that
differ in any recorded figure from session 24's, one line labelled LABEL (first10.sh's)."""
import csv
import json
import sys
from pathlib import Path

here = Path(__file__).parent
ref_path = here.parent / "motion_s24" / "centred" / "seed5000" / "robustness_episodes.csv"
FIELDS = ("success", "steps", "final_offset_mm", "time_to_image_s", "force_mean")


def episodes(path):
    return {(r["phantom"], r["condition"], r["seed"]): r for r in csv.DictReader(open(path))}


def differs(a, b, fields=FIELDS):
    return any(a[f] != b[f] for f in fields)


ref = episodes(ref_path)
if sys.argv[1:2] == ["seeds"]:
    eps = episodes(Path(sys.argv[2]) / "robustness_episodes.csv")
    print(f"{sys.argv[3] or '(none)':<90} seeds whose episode differs: {[key[2] for key in eps if differs(eps[key], ref[key])]}")
    sys.exit()
runs = {name: episodes(here / name / "robustness_episodes.csv") for name in ("native", "pinned", "pinned_static")}
print("| kernels | what chose them | cell | episodes | any figure differs | another outcome or length | success (session 24's) |")
print("|---|---|---|---|---|---|---|")
for name, eps in runs.items():
    k = json.loads((here / name / "robustness.json").read_text())["machine"]["kernels"]
    chose = f"OpenBLAS {'/'.join(k['openblas'])}, oneDNN {k['ONEDNN_MAX_CPU_ISA'] or 'its own'}"
    for cell in sorted({key[:2] for key in eps}):
        keys = [key for key in eps if key[:2] == cell]
        differ = sum(differs(eps[key], ref[key]) for key in keys)
        parted = sum(differs(eps[key], ref[key], ("success", "steps")) for key in keys)
        ok, ok_ref = (sum(d[key]["success"] == "True" for key in keys) for d in (eps, ref))
        print(f"| {name} | {chose} | {cell[0]} {cell[1]} | {len(keys)} | {differ} | {parted} | {ok} ({ok_ref}) |")
