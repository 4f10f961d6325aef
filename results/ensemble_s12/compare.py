"""Session 12: Table I (ours, success per cell) of the shipped general policy, its 8-round DAgger
fine-tune and the mean of the two, side by side, from the committed JSONs (seeds 5000-5029:
Table I's; seeds 6000-6029: the check on fresh seeds), and the mean of three (a second
fine-tune, seed 2, added). Run from the repository root."""

import json


def table(path):
    """Success per cell of a `sonobot experiment robustness` JSON (method ours)."""
    cells = json.load(open(path))["cells"]
    return {k: v["ours"]["success_rate"] for k, v in cells.items()}


def probe(*paths):
    """Success per cell of ensemble_cells.py JSONs."""
    return {k: v for p in paths for k, v in json.load(open(p))["cells"].items()}


def print_baseline_gaps(name, cells):
    """Points by which `cells` (seeds 5000-5029) lead session 9's baseline on the same seeds under
    interference, per phantom."""
    baseline = json.load(open("results/robustness_search20/robustness.json"))["cells"]
    for cond in ("interference-static", "interference-moved"):
        gaps = [round(100 * (cells[f"{ph}/{cond}"] - baseline[f"{ph}/{cond}"]["baseline"]["success_rate"]))
                for ph in ("phantom1", "phantom2", "phantom3", "spine")]
        print(f"{name} minus baseline, {cond} (phantoms 1-3, spine; points): {' / '.join(f'{g:+d}' for g in gaps)}")


def show(title, rows):
    cells = list(next(iter(rows.values())))
    print(f"\n{title}\n\n| cell | " + " | ".join(rows) + " |\n|---|" + "---|" * len(rows))
    for c in cells:
        print(f"| {c} | " + " | ".join(f"{100 * r[c]:.0f}%" for r in rows.values()) + " |")
    print("| mean | " + " | ".join(f"{100 * sum(r[c] for c in cells) / len(cells):.1f}%" for r in rows.values()) + " |")
    print("| cells >= 90% | " + " | ".join(str(sum(r[c] >= 0.9 - 1e-9 for c in cells)) for r in rows.values()) + " |")


if __name__ == "__main__":
    show("Seeds 5000-5029", {"general": table("results/robustness_general/robustness.json"),
                             "fine-tune": table("results/general_dagger/robustness.json"),
                             "mean of both (probe)": probe("results/ensemble_s12/weak_cells.json", "results/ensemble_s12/other_cells.json"),
                             "shipped ensemble": table("results/robustness_ensemble/robustness.json"),
                             "mean of three": table("results/ensemble_s12/ensemble3_seed5000/robustness.json")})
    show("Seeds 6000-6029", {"general": table("results/ensemble_s12/general_seed6000/robustness.json"),
                             "mean of both (probe)": probe("results/ensemble_s12/mean_seed6000.json"),
                             "mean of three": table("results/ensemble_s12/ensemble3_seed6000/robustness.json")})
    both = {"general": [table("results/robustness_general/robustness.json"), table("results/ensemble_s12/general_seed6000/robustness.json")],
            "ensemble": [table("results/robustness_ensemble/robustness.json"), probe("results/ensemble_s12/mean_seed6000.json")],
            "mean of three": [table("results/ensemble_s12/ensemble3_seed5000/robustness.json"),
                              table("results/ensemble_s12/ensemble3_seed6000/robustness.json")]}
    print("\nBoth seed sets (32 cell-runs, 960 episodes each): "
          + ", ".join(f"{k} {100 * sum(sum(t.values()) for t in v) / sum(len(t) for t in v):.1f}%" for k, v in both.items()))
    print_baseline_gaps("ensemble", table("results/robustness_ensemble/robustness.json"))
