"""Session 31: each hopper setting's episodes against the base's (results/motion2_s27/tuning, the centred
configuration), per cell: imaged, and the seeds gained and lost (with the final offset, mm, of each lost one).
python results/gate_s31/tuning/churn.py > results/gate_s31/tuning/churn.txt"""
import glob
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
BASE = ("results/motion2_s27/tuning", "policyrunsensemble3sweepstill")
CELLS = (("phantom3", "interference-moved"), ("phantom2", "interference-moved"), ("phantom2", "moved"))


def episodes(folder, tag):
    out = {}
    for f in glob.glob(f"{folder}/episodes/{tag}_*.json"):
        _, phantom, cond, _ = Path(f).stem.split("_")
        out.update({(phantom, cond, r["seed"]): r for r in json.load(open(f))})
    return out


base = episodes(*BASE)
tags = sorted({Path(f).stem.split("_")[0] for f in glob.glob(f"{HERE}/episodes/*.json")})
for tag in tags:
    runs, total = episodes(HERE, tag), 0
    for cell in CELLS:
        keys = sorted(k for k in runs if k[:2] == cell)
        gained = [k[2] for k in keys if runs[k]["success"] and not base[k]["success"]]
        lost = [f"{k[2]} ({runs[k]['final_offset_mm']:.1f})" for k in keys if base[k]["success"] and not runs[k]["success"]]
        imaged = sum(runs[k]["success"] for k in keys)
        total += imaged
        print(f"{tag:26s} {' '.join(cell):29s} {imaged} / {len(keys)} (base {sum(base[k]['success'] for k in keys)})  "
              f"gained {', '.join(map(str, gained)) or '-'}; lost {', '.join(lost) or '-'}")
    print(f"{tag:26s} all three cells: {total} / 180 (base {sum(r['success'] for k, r in base.items() if k[:2] in CELLS)})")
