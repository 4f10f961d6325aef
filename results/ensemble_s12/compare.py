"""Session 12: Table I (ours, success per cell) of the shipped general policy, its 8-round DAgger
fine-tune and the mean of the two, side by side, from the committed JSONs (seeds 5000-5029:
Table I's; seeds 6000-6029: the check on fresh seeds), and the mean of three (a second
fine-tune, seed 2, added). Run from the repository root."""

import json
from pathlib import Path


def table(path):
    """Success per cell of a `sonobot experiment robustness` JSON (method ours)."""
    cells = json.load(open(path))["cells"]
    return {k: v["ours"]["success_rate"] for k, v in cells.items()}


def probe(*paths):
    """Success per cell of ensemble_cells.py JSONs."""
    return {k: v for p in paths for k, v in json.load(open(p))["cells"].items()}


def pooled(*tables):
    """Success in % over every cell of `tables` (each cell of 30 trials)."""
    return 100 * sum(sum(t.values()) for t in tables) / sum(len(t) for t in tables)


def pooled_se(*tables):
    """Binomial standard error (points) of `pooled(*tables)`, each cell of 30 trials."""
    p, n = pooled(*tables) / 100, 30 * sum(len(t) for t in tables)
    return 100 * (p * (1 - p) / n) ** 0.5


def failures(path):
    """The failed episodes (method ours) of a robustness_episodes.csv: (failed, time-outs that
    ended within 10 mm of the target, time-outs farther off, safety stops by reason)."""
    import collections
    import csv

    failed = [r for r in csv.DictReader(open(path)) if r["method"] == "ours" and r["success"] == "False"]
    timeouts = [float(r["final_offset_mm"]) for r in failed if not r["safety_violation"]]
    near = sum(off <= 10.0 for off in timeouts)
    return len(failed), near, len(timeouts) - near, collections.Counter(r["safety_violation"] for r in failed if r["safety_violation"])


def lead(mine, shipped):
    """(points by which the pooled tables `mine` lead the pooled tables `shipped`, the standard
    error of that difference)."""
    return pooled(*mine) - pooled(*shipped), (pooled_se(*mine) ** 2 + pooled_se(*shipped) ** 2) ** 0.5


def print_shipping_rule(theirs, mine, theirs_name, mine_name, subject):
    """The figures of a shipping rule, from Table I cells by seed set (dicts seed -> cells) of the
    policy in place (`theirs`) and of the one that may replace it (`mine`): per seed set the
    pooled success of both and the lead; over all sets the lead with the standard error of the
    difference; the sets where `subject` ("the three are") is behind; and whether the rule (a lead
    of at least two standard errors, behind on none) is met."""
    seeds = list(theirs)
    for seed in seeds:
        print(f"- seeds {seed}-{seed + 29}: {theirs_name} {pooled(theirs[seed]):.1f}%, {mine_name} {pooled(mine[seed]):.1f}%, "
              f"lead {pooled(mine[seed]) - pooled(theirs[seed]):+.1f} points")
    ahead, se = lead(mine.values(), theirs.values())
    sets = {3: "three", 4: "four"}.get(len(seeds), str(len(seeds)))
    print(f"- all {sets} seed sets ({30 * sum(map(len, mine.values()))} episodes each): {theirs_name} {pooled(*theirs.values()):.1f}%, "
          f"{mine_name} {pooled(*mine.values()):.1f}%, lead {ahead:+.1f} points, standard error of the difference "
          f"{se:.1f} ({ahead / se:.1f} standard errors)")
    behind = [seed for seed in seeds if pooled(mine[seed]) < pooled(theirs[seed])]
    print(f"- seed sets where {subject} behind: {', '.join(map(str, behind)) or 'none'}")
    print(f"- shipping rule (lead >= 2 standard errors, behind on none): {'met' if ahead >= 2 * se and not behind else 'not met'}")


def failure_line(path):
    """`failures(path)` in words."""
    n, near, far, stops = failures(path)
    return (f"{n} ({near} time-outs within 10 mm of the target, {far} farther off, safety stops: "
            + (", ".join(f"{k} {v}" for k, v in sorted(stops.items())) or "none") + ")")


def print_weak_cells(runs):
    """For each entry of `runs` (name -> {seed: cells}): the cells below 90% on any of its seed
    sets, with their success on each set."""
    for name, r in runs.items():
        seeds = list(r)
        weak = [c for c in r[seeds[0]] if any(r[s][c] < 0.9 - 1e-9 for s in seeds)]
        print(f"- {name}, cells below 90% on any seed set ({' / '.join(map(str, seeds))}): "
              + (", ".join(f"{c} " + " / ".join(f"{100 * r[s][c]:.0f}" for s in seeds) + "%" for c in weak) or "none"))


def print_failures(folders):
    """For each entry of `folders` (name -> {seed: the folder holding its seedSEED/ Table I
    output}): `failure_line` per seed set."""
    for name, by_seed in folders.items():
        for seed, folder in by_seed.items():
            print(f"- {name}, failures on seeds {seed}-{seed + 29}: " + failure_line(Path(folder) / f"seed{seed}" / "robustness_episodes.csv"))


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


def compare_with_shipped(policies: dict[str, str]) -> None:
    """Table I (ours) of `policies` beside the shipped general policy and the shipped ensemble on
    both seed sets, the pooled figures and the gaps to session 9's baseline: one column per entry
    of `policies` (its name: the folder that holds its seed5000/ and seed6000/ Table I outputs,
    where measured). Then, for each of `policies` measured on both seed sets: its pooled lead over
    the shipped ensemble with the standard error of that difference, the cells below 90% on both
    seed sets, and its failures per seed set. The later sessions' comparisons print theirs with it.
    "shipped ensemble" is session 12's, shipped until session 18."""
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
          + ", ".join(f"{k} {pooled(*(s[k] for s in seeds.values())):.1f}%" for k in names))
    for name in seeds[5000]:
        print_baseline_gaps(name, seeds[5000][name])
    shipped = [s["shipped ensemble"] for s in seeds.values()]
    for name, folder in policies.items():
        if name not in names:
            continue
        mine = [s[name] for s in seeds.values()]
        ahead, se = lead(mine, shipped)
        print(f"\n{name}: pooled {ahead:+.1f} points against the shipped ensemble (standard error of the difference {se:.1f})")
        weak = [c for c in mine[0] if all(t[c] < 0.9 - 1e-9 for t in mine)]
        print("- below 90% on both seed sets: " + (", ".join(f"{c} " + " / ".join(f"{100 * t[c]:.0f}" for t in mine) + "%" for c in weak) or "none"))
        for seed in seeds:
            print(f"- failures, seeds {seed}-{seed + 29}: " + failure_line(Path(folder) / f"seed{seed}" / "robustness_episodes.csv"))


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
          + ", ".join(f"{k} {pooled(*v):.1f}%" for k, v in both.items()))
    print_baseline_gaps("ensemble", table("results/robustness_ensemble/robustness.json"))
