"""Session 19: the ensemble with the sweep gated on stillness (run_still.sh) against the plain
ensemble on seeds 5000, 6000, 7000 and 8000, with run.sh's ungated sweep beside them on the first
three: Table I per seed set, the pooled lead with the standard error of the difference and the
lead per seed set (run_still.sh's shipping rule), the split by the phantom's motion, the cells
below 90%, the failures and, on seeds 5000, the gaps to session 9's baseline. Run from the
repository root: python results/sweep_s19/compare_still.py > results/sweep_s19/compare_still.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
sys.path.insert(1, str(Path(__file__).resolve().parent))
from compare import print_baseline_gaps, print_failures, print_shipping_rule, print_weak_cells, show, table  # noqa: E402
from motion_split import MOTIONS, print_motion_split  # noqa: E402

HERE = Path("results/sweep_s19")
SEEDS = (5000, 6000, 7000, 8000)
FOLDERS = {"ensemble": {**{s: Path("results/ensemble3_s17") for s in SEEDS[:3]}, 8000: HERE / "plain"},
           "with the sweep": {s: HERE for s in SEEDS[:3]},
           "with the gated sweep": {s: HERE / "still" for s in SEEDS}}

if __name__ == "__main__":
    runs = {name: {s: table(f / f"seed{s}/robustness.json") for s, f in folders.items()} for name, folders in FOLDERS.items()}
    plain, gated = runs["ensemble"], runs["with the gated sweep"]
    for seed in SEEDS:
        show(f"Seeds {seed}-{seed + 29}", {name: r[seed] for name, r in runs.items() if seed in r})
    print()
    print_shipping_rule(plain, gated, "ensemble", "with the gated sweep", "the gated sweep is")
    print_motion_split(plain, gated, FOLDERS["ensemble"], FOLDERS["with the gated sweep"], SEEDS)
    print_weak_cells(runs)
    print_failures({name: FOLDERS[name] for name in ("ensemble", "with the gated sweep")})
    print()
    for name, r in runs.items():
        print_baseline_gaps(name, r[5000])
    print(f"\n(motion split: {'; '.join(MOTIONS)})")
