"""Session 33: the best measured configuration ("across": the centring, the surface frame and the gain across the array)
against the best by the rules ("eased", session 22's) on the fresh seed sets 11000 and 12000 (run.sh), with "surface"
(without the gain) beside them: Table I per seed set, run.sh's rule (the lead on the whole table with the standard error
of the difference; the whole table per seed set), the lead by motion and by phantom, the cells below 90% and the
failures; then, under no rule, what the gain does there (across against surface, the moving cells), and for each
configuration, from its every cell pooled over all the seed sets it ran on (seeds 5000-8000, 10000 and these two), the
whole table per set and over all of them, and how often a Table I of 30 trials per cell would have every cell at or above
90% if those pooled rates were the true ones and the cells independent, and the best configuration's failures per cell
over all its seed sets. Run from the repository root: python results/fresh_s33/compare.py > results/fresh_s33/compare.md"""

import collections
import csv
import importlib.util
import math
from pathlib import Path

# the surface frame's compare.py (its compare() and helpers), under another name
_spec = importlib.util.spec_from_file_location("surface_s32_compare", Path("results/surface_s32/compare.py").resolve())
surface = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(surface)
SEEDS, HERE = (11000, 12000), Path("results/fresh_s33")
EASED, SURFACE, ACROSS = "eased (best by the rules)", "centred, surface frame", "centred, surface frame, gain across the array"
FOLDERS = {name: {s: HERE / which for s in SEEDS} for name, which in ((EASED, "eased"), (SURFACE, "surface"), (ACROSS, "across"))}
EARLIER = {name: {s: Path(folder) for s in (*surface.SEEDS, 10000)}
           for name, folder in ((EASED, "results/motion_s24/eased"), (SURFACE, "results/surface_s32"), (ACROSS, "results/across_s32"))}
"""Each configuration's earlier Table I's (motion v2): seeds 5000-8000 and the fresh set 10000."""


def every_set(name):
    """{seed: folder} of all the seed sets `name` ran on, the earlier ones first."""
    return {**EARLIER[name], **FOLDERS[name]}


def all_at_90(p: float, n: int = 30) -> float:
    """The chance that a cell of `n` trials with success rate `p` images at least 90% of them."""
    k0 = math.ceil(0.9 * n - 1e-9)
    return sum(math.comb(n, k) * p ** k * (1 - p) ** (n - k) for k in range(k0, n + 1))


def print_every_cell_chance(swept, names=None):
    """Per configuration (`names`, default all of FOLDERS): each cell pooled over all its seed sets, the whole table per set and pooled, the weakest cells,
    and the product over the cells of `all_at_90` (the chance that one Table I has every cell at or above 90%, under the model of the module's doc)."""
    for name in names or FOLDERS:
        by_seed = every_set(name)
        tables = [swept.table(f / f"seed{s}/robustness.json") for s, f in by_seed.items()]
        pooled = {c: sum(t[c] for t in tables) / len(tables) for c in tables[0]}
        chance = math.prod(all_at_90(p) for p in pooled.values())
        weak = sorted(pooled.items(), key=lambda kv: kv[1])[:3]
        means = ", ".join(f"{s} {100 * sum(t.values()) / len(t):.1f}%" for s, t in zip(by_seed, tables))
        print(f"- {name}, {len(tables)} seed sets ({30 * len(tables)} episodes per cell): whole table "
              f"{100 * sum(pooled.values()) / len(pooled):.1f}% ({means}); weakest cells "
              + ", ".join(f"{c} {100 * p:.1f}%" for c, p in weak)
              + f"; a Table I with every cell >= 90%: {100 * chance:.0f}% of the time")


def print_cell_failures(name):
    """`name`'s failures over all its seed sets, per cell with any: time-outs within 10 mm of the target, farther off,
    and safety stops by reason."""
    kinds = collections.defaultdict(collections.Counter)
    for seed, folder in every_set(name).items():
        for r in csv.DictReader(open(folder / f"seed{seed}" / "robustness_episodes.csv")):
            if r["method"] == "ours" and r["success"] == "False":
                off = "within 10 mm" if float(r["final_offset_mm"]) <= 10.0 else "farther off"
                kinds[f"{r['phantom']}/{r['condition']}"][r["safety_violation"] or f"time-outs {off}"] += 1
    for cell, k in sorted(kinds.items(), key=lambda kv: -sum(kv[1].values())):
        print(f"- {cell}: {sum(k.values())} (" + ", ".join(f"{what} {n}" for what, n in sorted(k.items())) + ")")


if __name__ == "__main__":
    surface.compare(FOLDERS, EASED, ACROSS, "the best measured configuration against the best by the rules", seeds=SEEDS)
    swept = surface.swept
    moving = swept.MOTIONS["moving phantom (moved, interference-moved)"]
    runs = {name: {s: swept.table(f / f"seed{s}/robustness.json") for s, f in by_seed.items()} for name, by_seed in FOLDERS.items()}
    a, e = swept.lead([swept.part(runs[ACROSS][s], moving) for s in SEEDS], [swept.part(runs[SURFACE][s], moving) for s in SEEDS])
    w, f = swept.lead([runs[ACROSS][s] for s in SEEDS], [runs[SURFACE][s] for s in SEEDS])
    print(f"\nNo rule: the gain across the array against the surface frame without it, moving cells {a:+.1f} points (standard "
          f"error {e:.1f}), whole table {w:+.1f} (standard error {f:.1f})")
    print("\nEvery cell pooled over all the seed sets each configuration ran on (motion v2):")
    print_every_cell_chance(swept)
    print(f"\nThe failures of {ACROSS} over all its seed sets, per cell:")
    print_cell_failures(ACROSS)
