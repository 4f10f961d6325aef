"""Session 22: the shipped ensemble with the eased press (run.sh) against the plain ensemble on
seeds 5000, 6000, 7000 and 8000: Table I per seed set, run.sh's rule (the lead on the dome's four
cells with the standard error of the difference; the whole table per seed set), the split by the
phantom's motion, the cells below 90%, the failures, the gaps to session 9's baseline on seeds 5000 under
interference, and whether the plain ensemble repeats at
HEAD on seeds 5000's dome cells. Run from the repository root:
python results/ease_s22/compare.py > results/ease_s22/compare.md"""

import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
sys.path.insert(1, str(Path(__file__).resolve().parent.parent / "sweep_s19"))
from compare import lead, print_baseline_gaps, print_failures, print_shipping_rule, print_weak_cells, show, table  # noqa: E402
from motion_split import print_motion_split  # noqa: E402

HERE = Path("results/ease_s22")
SEEDS = (5000, 6000, 7000, 8000)
FOLDERS = {"ensemble": {**{s: Path("results/ensemble3_s17") for s in SEEDS[:3]}, 8000: Path("results/sweep_s19/plain")},
           "with the eased press": {s: HERE for s in SEEDS}}


def dome(cells):
    """The phantom-3 cells of a table."""
    return {k: v for k, v in cells.items() if k.startswith("phantom3/")}


def episode_rows(path, phantom):
    """(seed, condition, success, steps) of the episodes of `phantom` in a robustness_episodes.csv."""
    return [(r["seed"], r["condition"], r["success"], r["steps"]) for r in csv.DictReader(open(path))
            if r["method"] == "ours" and r["phantom"] == phantom]


def rule_line(script, part, ahead, se, mine, theirs):
    """The verdict of `script`'s rule: a lead of `ahead` points (standard error `se`) on `part` of
    the table of at least two standard errors, and `mine` (tables by seed set) behind `theirs` on
    the whole table on no seed set (compared in episodes of the 30-trial cells, so that the rounding of the success
    rates does not put an equal set behind); ends with a blank line."""
    def imaged(cells):
        return sum(round(30 * v) for v in cells.values())

    behind = [s for s in mine if imaged(mine[s]) < imaged(theirs[s])]
    met = ahead >= 2 * se and not behind
    return (f"{script}'s rule: {part} lead ≥ 2 standard errors {'✓' if ahead >= 2 * se else '✗'}; behind on the whole table on "
            f"{', '.join(map(str, behind)) or 'no seed set'}: the rule is {'met' if met else 'not met'}\n")


if __name__ == "__main__":
    runs = {name: {s: table(f / f"seed{s}/robustness.json") for s, f in folders.items()} for name, folders in FOLDERS.items()}
    plain, eased = runs["ensemble"], runs["with the eased press"]
    for seed in SEEDS:
        show(f"Seeds {seed}-{seed + 29}", {name: r[seed] for name, r in runs.items()})
    print("\nThe whole table (with session 19's rule for a shipped policy, which run.sh does not use):\n")
    print_shipping_rule(plain, eased, "ensemble", "with the eased press", "the eased press is")
    ahead, se = lead([dome(eased[s]) for s in SEEDS], [dome(plain[s]) for s in SEEDS])
    print(f"\nThe dome's four cells over the four seed sets (480 episodes each): lead {ahead:+.1f} points, "
          f"standard error of the difference {se:.1f} ({ahead / se:.1f} standard errors)")
    for seed in SEEDS:
        print(f"- seeds {seed}: " + ", ".join(f"{k.split('/')[1]} {100 * plain[seed][k]:.0f} → {100 * eased[seed][k]:.0f}%" for k in dome(plain[seed])))
    print("\n" + rule_line("run.sh", "dome", ahead, se, eased, plain))
    print_motion_split(plain, eased, FOLDERS["ensemble"], FOLDERS["with the eased press"], SEEDS, "with the eased press", "the eased press")
    print_weak_cells(runs)
    print_failures(FOLDERS)
    print()
    for name, r in runs.items():
        print_baseline_gaps(name, r[5000])
    same = episode_rows(HERE / "plain_seed5000/robustness_episodes.csv", "phantom3") == \
        episode_rows(Path("results/ensemble3_s17/seed5000/robustness_episodes.csv"), "phantom3")
    print(f"\nThe plain ensemble at HEAD on seeds 5000's dome cells repeats session 17's episodes (seed, success, steps): {same}")
