"""Session 22: the shipped ensemble with session 19's gated sweep and the eased press
(run_swept.sh) against the eased press alone (run.sh), with the plain ensemble and the gated sweep
alone (session 19) beside them, on seeds 5000, 6000, 7000 and 8000: Table I per seed set,
run_swept.sh's rule (the lead on the static cells with the standard error of the difference; the
whole table per seed set), the split by the phantom's motion, the cells below 90%, the failures and
the gaps to session 9's baseline on seeds 5000. Run from the repository root:
python results/ease_s22/compare_swept.py > results/ease_s22/compare_swept.md"""

import importlib.util
from pathlib import Path

# this folder's compare.py (the plain ensemble and the eased press, and the helpers it imports),
# loaded under another name: session 12's compare.py, which it imports, is also called compare
_spec = importlib.util.spec_from_file_location("ease_s22_compare", Path(__file__).resolve().parent / "compare.py")
run_one = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_one)
lead, print_baseline_gaps, show, table, rule_line = run_one.lead, run_one.print_baseline_gaps, run_one.show, run_one.table, run_one.rule_line
print_weak_cells, print_failures = run_one.print_weak_cells, run_one.print_failures
print_motion_split, SEEDS = run_one.print_motion_split, run_one.SEEDS
FOLDERS = {**run_one.FOLDERS, "with the gated sweep": {s: Path("results/sweep_s19/still") for s in SEEDS},
           "with the gated sweep and the eased press": {s: run_one.HERE / "swept" for s in SEEDS}}
from motion_split import MOTIONS  # noqa: E402  (on the path compare.py set)


def part(cells, conditions):
    """The cells of a table under `conditions`."""
    return {k: v for k, v in cells.items() if k.split("/")[1] in conditions}


if __name__ == "__main__":
    runs = {name: {s: table(f / f"seed{s}/robustness.json") for s, f in folders.items()} for name, folders in FOLDERS.items()}
    eased, both = runs["with the eased press"], runs["with the gated sweep and the eased press"]
    for seed in SEEDS:
        show(f"Seeds {seed}-{seed + 29}", {name: r[seed] for name, r in runs.items()})
    print()
    for name, r in runs.items():
        print(f"- {name}: " + ", ".join(f"{100 * sum(r[s].values()) / len(r[s]):.1f}%" for s in SEEDS)
              + f"; all four (1920 episodes) {100 * sum(sum(r[s].values()) for s in SEEDS) / sum(len(r[s]) for s in SEEDS):.1f}%")
    statics = MOTIONS["static phantom (static, interference-static)"]
    ahead, se = lead([part(both[s], statics) for s in SEEDS], [part(eased[s], statics) for s in SEEDS])
    print(f"\nThe static cells over the four seed sets (960 episodes each), the gated sweep and the eased press against the eased press: "
          f"lead {ahead:+.1f} points, standard error of the difference {se:.1f} ({ahead / se:.1f} standard errors)")
    print(rule_line("run_swept.sh", "static", ahead, se, both, eased))
    print_motion_split(eased, both, FOLDERS["with the eased press"], FOLDERS["with the gated sweep and the eased press"], SEEDS,
                       "with the gated sweep and the eased press", "the sweep", "with the eased press")
    print_weak_cells(runs)
    print_failures({name: FOLDERS[name] for name in ("with the gated sweep and the eased press",)})
    print()
    for name, r in runs.items():
        print_baseline_gaps(name, r[5000])
