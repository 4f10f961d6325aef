"""Session 13: Table I (ours, success per cell) of the fine-tune without demonstrations
(runs/general_nodemo_seed3) alone and as an ensemble member, of the mean of the general policy
and a fine-tune on the weakest cells' conditions (runs/general_weak_seed4), and of the shipped
ensemble extended by it (ensemble_w3.sh), beside the general policy and the shipped ensemble,
on seeds 5000-5029 and 6000-6029, from the committed JSONs; then the pooled figures (both seed
sets) and the gaps to session 9's baseline under interference. Run from the repository root:
python results/ensemble_s13/compare.py > results/ensemble_s13/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import pooled, print_baseline_gaps, probe, show, table  # noqa: E402

S13 = "results/ensemble_s13"
seeds = {
    5000: {"general": table("results/robustness_general/robustness.json"),
           "shipped ensemble": table("results/robustness_ensemble/robustness.json"),
           "no-demo fine-tune": table("results/general_dagger_nodemo/seed3/robustness.json"),
           "general + no-demo": table(f"{S13}/nd2_seed5000/robustness.json"),
           "shipped members + no-demo": table(f"{S13}/nd3_seed5000/robustness.json"),
           "general + weak-cell fine-tune": table(f"{S13}/weak2_seed5000/robustness.json"),
           "shipped ensemble + weak-cell fine-tune": table(f"{S13}/w3_seed5000/robustness.json")},
    6000: {"general": table("results/ensemble_s12/general_seed6000/robustness.json"),
           "shipped ensemble": probe("results/ensemble_s12/mean_seed6000.json"),
           "no-demo fine-tune": table(f"{S13}/nodemo_seed6000/robustness.json"),
           "general + no-demo": table(f"{S13}/nd2_seed6000/robustness.json"),
           "shipped members + no-demo": table(f"{S13}/nd3_seed6000/robustness.json"),
           "general + weak-cell fine-tune": table(f"{S13}/weak2_seed6000/robustness.json"),
           "shipped ensemble + weak-cell fine-tune": table(f"{S13}/w3_seed6000/robustness.json")},
}
for seed, rows in seeds.items():
    show(f"Seeds {seed}-{seed + 29}", rows)
print("\nBoth seed sets (32 cell-runs, 960 episodes each): "
      + ", ".join(f"{k} {pooled(*(s[k] for s in seeds.values())):.1f}%" for k in seeds[5000]))
print("Cells >= 90% on both seed sets: "
      + ", ".join(f"{k} {sum(all(s[k][c] >= 0.9 - 1e-9 for s in seeds.values()) for c in seeds[5000][k])}" for k in seeds[5000]))
for name in seeds[5000]:
    print_baseline_gaps(name, seeds[5000][name])


def failure_kinds(path):
    """The failed episodes of a robustness_episodes.csv by condition: a safety stop, or where the
    time-out ended (lateral offset from the target: near < 8 mm, 8-15 mm, lost > 15 mm)."""
    import collections
    import csv

    kinds = collections.defaultdict(collections.Counter)
    for r in csv.DictReader(open(path)):
        if r["success"] == "True":
            continue
        off = float(r["final_offset_mm"])
        kinds[r["condition"]]["safety stop" if r["safety_violation"] else "near < 8 mm" if off < 8 else "8-15 mm" if off < 15 else "lost > 15 mm"] += 1
    return kinds


print("\nFailures of the shipped ensemble, seeds 5000-5029 (all phantoms), by condition:")
for cond, kinds in failure_kinds("results/robustness_ensemble/robustness_episodes.csv").items():
    print(f"- {cond}: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
