"""Session 19: the shipped ensemble with the sweep (run.sh: runs/ensemble3_sweep) against the same
ensemble without it (results/ensemble3_s17) on seeds 5000, 6000 and 7000: Table I per seed set,
the pooled lead with the standard error of the difference and the lead per seed set (run.sh's
shipping rule), the same split by the phantom's motion with the episodes the sweep gained and
lost, the cells below 90%, the failures and, on seeds 5000, the gaps to session 9's baseline. Run from the repository root:
python results/sweep_s19/compare.py > results/sweep_s19/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
sys.path.insert(1, str(Path(__file__).resolve().parent))
from compare import print_baseline_gaps, print_failures, print_shipping_rule, print_weak_cells, show, table  # noqa: E402
from motion_split import print_motion_split  # noqa: E402

HERE, PLAIN = Path("results/sweep_s19"), Path("results/ensemble3_s17")
SEEDS = (5000, 6000, 7000)
if __name__ == "__main__":
    plain = {seed: table(PLAIN / f"seed{seed}/robustness.json") for seed in SEEDS}
    swept = {seed: table(HERE / f"seed{seed}/robustness.json") for seed in SEEDS}
    for seed in SEEDS:
        show(f"Seeds {seed}-{seed + 29}", {"ensemble": plain[seed], "ensemble with the sweep": swept[seed]})
    print()
    print_shipping_rule(plain, swept, "ensemble", "with the sweep", "the sweep is")
    print_motion_split(plain, swept, dict.fromkeys(SEEDS, PLAIN), dict.fromkeys(SEEDS, HERE), SEEDS)
    print_weak_cells({"ensemble": plain, "with the sweep": swept})
    print_failures({"ensemble": dict.fromkeys(SEEDS, PLAIN), "with the sweep": dict.fromkeys(SEEDS, HERE)})
    print()
    for name, runs in (("ensemble", plain), ("with the sweep", swept)):
        print_baseline_gaps(name, runs[5000])
