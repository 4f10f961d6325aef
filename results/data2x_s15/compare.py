"""Session 15: Table I (ours, success per cell) of the general policy's warm start on the SR model
trained on twice the episodes (policy.sh: runs/general_2x), beside the shipped general policy and
the shipped ensemble, on the seed sets measured so far, from the committed JSONs; then the pooled
figures and the gaps to session 9's baseline under interference (seeds 5000-5029). Run from the
repository root: python results/data2x_s15/compare.py > results/data2x_s15/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import print_baseline_gaps, probe, show, table  # noqa: E402


def compare(policies: dict[str, str]) -> None:
    """Print the comparison with one column more per entry of `policies` (its name: the folder
    that holds its seed5000/ and seed6000/ Table I outputs, where measured)."""
    seeds = {
        5000: {"general": table("results/robustness_general/robustness.json"),
               "shipped ensemble": table("results/robustness_ensemble/robustness.json")},
        6000: {"general": table("results/ensemble_s12/general_seed6000/robustness.json"),
               "shipped ensemble": probe("results/ensemble_s12/mean_seed6000.json")},
    }
    for seed, rows in seeds.items():
        for name, folder in policies.items():
            path = Path(folder) / f"seed{seed}" / "robustness.json"
            if path.exists():
                rows[name] = table(path)
        show(f"Seeds {seed}-{seed + 29}", rows)
    names = [k for k in seeds[5000] if all(k in s for s in seeds.values())]
    print("\nSeed sets measured by every policy (960 episodes each where both): "
          + ", ".join(f"{k} {100 * sum(sum(s[k].values()) for s in seeds.values()) / sum(len(s[k]) for s in seeds.values()):.1f}%"
                      for k in names))
    for name in seeds[5000]:
        print_baseline_gaps(name, seeds[5000][name])


if __name__ == "__main__":
    compare({"general on 2x SR data": "results/data2x_s15"})
