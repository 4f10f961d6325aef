"""Session 23: the best configuration of session 22 (the shipped ensemble with the gated sweep and the
eased press, results/ease_s22/swept) with the centring by the US image (run.sh) against it without, on
seeds 5000, 6000, 7000 and 8000: Table I per seed set, run.sh's rule (the lead on the moving cells with
the standard error of the difference; the whole table per seed set), the split by the phantom's motion,
the cells below 90%, the failures and the gaps to session 9's baseline on seeds 5000. Run from the
repository root: python results/track_s23/compare.py > results/track_s23/compare.md"""

import importlib.util
from pathlib import Path

# session 22's compare_swept.py (its folders and the helpers it loads), under another name
_spec = importlib.util.spec_from_file_location("ease_s22_compare_swept", Path("results/ease_s22/compare_swept.py").resolve())
swept = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(swept)
SEEDS, BEST = swept.SEEDS, "with the gated sweep and the eased press"
MINE = BEST + " and the centring"
FOLDERS = {"ensemble": swept.FOLDERS["ensemble"], BEST: swept.FOLDERS[BEST], MINE: {s: Path("results/track_s23") for s in SEEDS}}


if __name__ == "__main__":
    runs = {name: {s: swept.table(f / f"seed{s}/robustness.json") for s, f in folders.items()} for name, folders in FOLDERS.items()}
    best, mine = runs[BEST], runs[MINE]
    for seed in SEEDS:
        swept.show(f"Seeds {seed}-{seed + 29}", {name: r[seed] for name, r in runs.items()})
    print()
    for name, r in runs.items():
        print(f"- {name}: " + ", ".join(f"{100 * sum(r[s].values()) / len(r[s]):.1f}%" for s in SEEDS)
              + f"; all four (1920 episodes) {100 * sum(sum(r[s].values()) for s in SEEDS) / sum(len(r[s]) for s in SEEDS):.1f}%")
    moving = swept.MOTIONS["moving phantom (moved, interference-moved)"]
    ahead, se = swept.lead([swept.part(mine[s], moving) for s in SEEDS], [swept.part(best[s], moving) for s in SEEDS])
    print(f"\nThe moving cells over the four seed sets (960 episodes each), the centring added against the best configuration: "
          f"lead {ahead:+.1f} points, standard error of the difference {se:.1f} ({ahead / se:.1f} standard errors)")
    print(swept.rule_line("run.sh", "moving", ahead, se, mine, best))
    swept.print_motion_split(best, mine, FOLDERS[BEST], FOLDERS[MINE], SEEDS, "with the centring", "the centring", "without")
    swept.print_weak_cells(runs)
    swept.print_failures({name: FOLDERS[name] for name in (BEST, MINE)})
    print()
    for name, r in runs.items():
        swept.print_baseline_gaps(name, r[5000])
