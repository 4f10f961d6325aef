"""Session 32: the centred configuration with the desired force in the surface's frame (run.sh) against the same
configuration in the world frame (results/motion_s24/centred), seeds 5000, 6000, 7000 and 8000 (motion v2): Table I per
seed set, run.sh's rule (the lead on the whole table with the standard error of the difference; the whole table per
seed set), the split by the phantom's motion, the cells below 90%, the failures and the gaps to the depth-camera
baseline. Run from the repository root: python results/surface_s32/compare.py > results/surface_s32/compare.md"""

import importlib.util
from pathlib import Path

# session 24's compare.py (its folders and the helpers it loads), under another name
_spec = importlib.util.spec_from_file_location("motion_s24_compare", Path("results/motion_s24/compare.py").resolve())
motion = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(motion)
swept, SEEDS = motion.swept, motion.SEEDS
WORLD, SURFACE = "centred, world frame", "centred, surface frame"
FOLDERS = {WORLD: motion.V2["centred, motion v2"], SURFACE: {s: Path("results/surface_s32") for s in SEEDS}}
ALL = tuple(c for conds in swept.MOTIONS.values() for c in conds)


def compare(folders, base, mine, subject, rule_conditions=None, seeds=SEEDS, script="run.sh"):
    """Print the comparison of `mine` against `base` (names in `folders`: name -> {seed: folder}) on `seeds`: Table I per
    seed set, `script`'s rule on the whole table (or, with `rule_conditions`, on the cells of those conditions) with
    `subject` (what `mine` adds) in its line, the lead by the phantom's motion and by phantom, the cells below 90%, the
    failures and (on seeds 5000-8000, where it ran) the gaps to the baseline."""
    runs = {name: {s: swept.table(f / f"seed{s}/robustness.json") for s, f in by_seed.items()} for name, by_seed in folders.items()}
    theirs, ours = runs[base], runs[mine]
    baseline = motion.baseline_cells() if tuple(seeds) == SEEDS else {}
    motion.print_seed_sets(runs, baseline, cells_at_90=True)
    conds = rule_conditions or ALL
    ahead, se = swept.lead([swept.part(ours[s], conds) for s in seeds], [swept.part(theirs[s], conds) for s in seeds])
    part = "whole" if rule_conditions is None else "moving"
    sets = motion.SETS.get(len(seeds), f"all {len(seeds)}").replace("all ", "the ")
    n = 30 * len(seeds) * len(swept.part(ours[seeds[0]], conds))
    what = f"The {'whole table' if rule_conditions is None else 'moving cells'} over {sets} seed sets ({n:,} episodes each)"
    print(f"\n{what}, {subject}: lead {ahead:+.1f} points, standard error of the difference {se:.1f} ({ahead / se:.1f} standard errors)")
    print(swept.rule_line(script, part, ahead, se, ours, theirs))
    for label, cs in swept.MOTIONS.items():
        a, e = swept.lead([swept.part(ours[s], cs) for s in seeds], [swept.part(theirs[s], cs) for s in seeds])
        print(f"- {label}: lead {a:+.1f} points (standard error {e:.1f})")
    for phantom in motion.PHANTOMS:
        cells = [f"{phantom}/{c}" for c in ALL]
        a, e = swept.lead([{k: ours[s][k] for k in cells} for s in seeds], [{k: theirs[s][k] for k in cells} for s in seeds])
        print(f"- {phantom}'s four cells: lead {a:+.1f} points (standard error {e:.1f})")
    swept.print_weak_cells(runs)
    swept.print_failures(folders)
    motion.print_moving_outcomes(folders)
    print()
    motion.print_baseline_gaps(runs, baseline)


if __name__ == "__main__":
    compare(FOLDERS, WORLD, SURFACE, "the surface frame against the world frame")
