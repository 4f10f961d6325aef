"""Session 24: Table I (ours) on version 2 of the motion model (run.sh) beside the same configurations on
version 1 (session 23, results/track_s23/compare.py), seeds 5000, 6000, 7000 and 8000: Table I per seed set,
run.sh's rule (the centring's lead on the moving cells with the standard error of the difference; the whole
table per seed set), the split by the phantom's motion, the cells below 90%, the failures, and the gaps to the
depth-camera baseline (its moving cells run again on version 2 where run.sh ran them, its static cells
session 9's). Run from the repository root: python results/motion_s24/compare.py > results/motion_s24/compare.md"""

import collections
import csv
import importlib.util
import json
from pathlib import Path

# session 23's compare.py (its folders and the helpers it loads), under another name
_spec = importlib.util.spec_from_file_location("track_s23_compare", Path("results/track_s23/compare.py").resolve())
track = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(track)
swept = track.swept
SEEDS, HERE = track.SEEDS, Path("results/motion_s24")
V1 = {"eased, motion v1": track.FOLDERS[track.BEST], "centred, motion v1": track.FOLDERS[track.MINE]}
V2 = {"eased, motion v2": {s: HERE / "eased" for s in SEEDS}, "centred, motion v2": {s: HERE / "centred" for s in SEEDS}}
PHANTOMS = ("phantom1", "phantom2", "phantom3", "spine")
SETS = {2: "both", 4: "all four"}
"""How the summaries name all of a number of seed sets."""
PLAIN_V1 = track.FOLDERS["ensemble"]  # the shipped ensemble alone (sessions 17 and 19)


def plain_runs():
    """{name: {seed: cells}} of the shipped ensemble alone on motion v1 and, where run.sh plain ran (its moving cells),
    on motion v2 (the static cells are v1's: a static phantom does not depend on the motion model); {} if not run."""
    if not all((HERE / "plain" / f"seed{s}" / "robustness.json").exists() for s in SEEDS):
        return {}
    v1 = {s: swept.table(f / f"seed{s}/robustness.json") for s, f in PLAIN_V1.items()}
    v2 = {s: {k: (swept.table(HERE / "plain" / f"seed{s}/robustness.json").get(k, v) if "moved" in k else v) for k, v in v1[s].items()}
          for s in SEEDS}
    return {"ensemble, motion v1": v1, "ensemble, motion v2": v2}


def baseline_cells():
    """{seed: {cell: success}} of the baseline: its moving cells from run.sh (version 2) where run, its static
    cells session 9's (seeds 5000; a static phantom does not depend on the motion model)."""
    static = json.load(open("results/robustness_search20/robustness.json"))["cells"]
    out = {}
    for seed in SEEDS:
        path = HERE / "baseline" / f"seed{seed}" / "robustness.json"
        if path.exists():
            cells = {k: v["baseline"]["success_rate"] for k, v in json.load(open(path))["cells"].items()}
            if seed == 5000:
                cells |= {k: v["baseline"]["success_rate"] for k, v in static.items() if k.split("/")[1].endswith("static")}
            out[seed] = cells
    return out


def print_seed_sets(runs, baseline, cells_at_90=False):
    """Table I per seed set of every entry of `runs` (name -> {seed: cells}; the seed sets of its first entry), with the
    baseline's column where it has a whole table (seeds 5000), then each entry's mean per seed set and over all of them
    (and, with `cells_at_90`, its cells at or above 90% per set)."""
    seeds = list(next(iter(runs.values())))
    for seed in seeds:
        rows = {name: r[seed] for name, r in runs.items()}
        if set(baseline.get(seed, ())) == set(next(iter(runs.values()))[seed]):  # a whole table (seeds 5000)
            rows["baseline, motion v2"] = baseline[seed]
        swept.show(f"Seeds {seed}-{seed + 29}", rows)
    print()
    for name, r in runs.items():
        at_90 = f"; cells >= 90% per set: {' / '.join(str(sum(v >= 0.9 - 1e-9 for v in r[s].values())) for s in seeds)}"
        episodes = sum(30 * len(r[s]) for s in seeds)
        print(f"- {name}: " + ", ".join(f"{100 * sum(r[s].values()) / len(r[s]):.1f}%" for s in seeds)
              + f"; {SETS.get(len(seeds), f'all {len(seeds)}')} ({episodes} episodes) "
              + f"{100 * sum(sum(r[s].values()) for s in seeds) / sum(len(r[s]) for s in seeds):.1f}%"
              + (at_90 if cells_at_90 else ""))


def print_moving_outcomes(folders):
    """Per entry of `folders` (name -> {seed: folder}): how its moving cells' episodes over all seed sets ended
    (imaged, safety stops on the dome and elsewhere, time-outs within 10 mm of the target and farther off)."""
    for name, by_seed in folders.items():
        c = collections.Counter()
        for seed, folder in by_seed.items():
            for r in csv.DictReader(open(Path(folder) / f"seed{seed}" / "robustness_episodes.csv")):
                if r["method"] != "ours" or r["condition"] not in ("moved", "interference-moved"):
                    continue
                if r["success"] == "True":
                    c["imaged"] += 1
                elif r["safety_violation"]:
                    c[f"safety stops on the {'dome' if r['phantom'] == 'phantom3' else 'other phantoms'}"] += 1
                else:
                    c["time-outs " + ("within 10 mm" if float(r["final_offset_mm"]) <= 10 else "farther off")] += 1
        print(f"- {name}, the moving cells' {sum(c.values())} episodes: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))


def print_baseline_gaps(runs, baseline):
    """Per seed set with a baseline run: the points by which each of `runs` leads it per phantom and condition
    (all but static)."""
    for seed, base in baseline.items():
        for name, r in runs.items():
            for cond in ("interference-static", "moved", "interference-moved"):
                if f"phantom1/{cond}" in base:
                    gaps = [round(100 * (r[seed][f"{ph}/{cond}"] - base[f"{ph}/{cond}"])) for ph in PHANTOMS]
                    print(f"- seeds {seed}, {name} minus baseline, {cond} (phantoms 1-3, spine; points): "
                          + " / ".join(f"{g:+d}" for g in gaps))


if __name__ == "__main__":
    folders = {**V1, **V2}
    plain = plain_runs()
    runs = plain | {name: {s: swept.table(f / f"seed{s}/robustness.json") for s, f in by_seed.items()} for name, by_seed in folders.items()}
    eased, centred = runs["eased, motion v2"], runs["centred, motion v2"]
    baseline = baseline_cells()
    print_seed_sets(runs, baseline)
    moving = swept.MOTIONS["moving phantom (moved, interference-moved)"]
    for name, (a, b) in {"motion v1": ("eased, motion v1", "eased, motion v2"),
                         "motion v1, centred": ("centred, motion v1", "centred, motion v2")}.items():
        ahead, se = swept.lead([swept.part(runs[b][s], moving) for s in SEEDS], [swept.part(runs[a][s], moving) for s in SEEDS])
        print(f"- the moving cells, {b} against {a}: {ahead:+.1f} points (standard error {se:.1f})")
    ahead, se = swept.lead([swept.part(centred[s], moving) for s in SEEDS], [swept.part(eased[s], moving) for s in SEEDS])
    print(f"\nThe moving cells over the four seed sets (960 episodes each) on motion v2, the centring added against the eased press: "
          f"lead {ahead:+.1f} points, standard error of the difference {se:.1f} ({ahead / se:.1f} standard errors)")
    print(swept.rule_line("run.sh", "moving", ahead, se, centred, eased))
    swept.print_motion_split(eased, centred, V2["eased, motion v2"], V2["centred, motion v2"], SEEDS, "with the centring", "the centring",
                             "without")
    swept.print_weak_cells(runs)
    swept.print_failures(V2)
    plain_folders = {"ensemble, motion v1": PLAIN_V1, "ensemble, motion v2": {s: HERE / "plain" for s in SEEDS}} if plain else {}
    print_moving_outcomes(plain_folders | folders)
    print()
    print_baseline_gaps({name: runs[name] for name in V2}, baseline)
