"""Session 34: Table I of the best configuration by the rules (since session 33: "across", run.sh) against the
depth-camera baseline (run.sh baseline) on the fresh seed sets 11000 and 12000 pooled (60 trials per cell and method),
beside the paper's Table I: per cell the success rate and the mean time to image of the imaged trials, the lead in
points, and the paper's figures (ours and the Ensenso N35; the paper has no moving cells for the N35 and no spine);
then the lead per condition over phantoms 1-3 and the spine. Writes table1.md and table1.json here. Run from the
repository root: python results/fresh_s33/table1.py"""

import json
from pathlib import Path

from sonobot.experiments.robustness import CONDITIONS, PHANTOMS

HERE, SEEDS = Path("results/fresh_s33"), (11000, 12000)
RUNS = {"ours": HERE / "across", "baseline": HERE / "baseline"}
PAPER = {  # the paper's Table I: (ours, N35) per phantom 1-3 and condition; None where it has no figure
    "static": ((1.0, 0.8), (0.9, 0.7), (0.9, 0.7)),
    "interference-static": ((0.8, 0.6), (0.9, 0.5), (0.7, 0.6)),
    "moved": ((0.8, None), (0.8, None), (0.7, None)),
    "interference-moved": ((0.7, None), (0.6, None), (0.6, None)),
}


def pooled(method: str, folders: dict | None = None) -> dict:
    """{cell: (success rate, mean time to image in s or None, trials)} of `method` over the seed sets of `folders`
    ({seed: the folder holding seedSEED/robustness.json}; default SEEDS in RUNS[method])."""
    out = {}
    for seed, folder in (folders or {s: RUNS[method] for s in SEEDS}).items():
        data = json.loads((folder / f"seed{seed}" / "robustness.json").read_text())
        for cell, by_method in data["cells"].items():
            r = by_method[method]
            imaged = r["success_rate"] * data["trials"]
            k, t, n = out.get(cell, (0.0, 0.0, 0))
            out[cell] = (k + imaged, t + (r["time_to_image_s"] or 0.0) * imaged, n + data["trials"])
    return {c: (k / n, t / k if k else None, n) for c, (k, t, n) in out.items()}


def pct(p) -> str:
    """A rate as a whole percentage, or a dash for none."""
    return "—" if p is None else f"{100 * p:.0f}%"


def table(ours: dict, base: dict, seeds: str) -> tuple[list, dict]:
    """Table I's lines and its {cell: figures} from `pooled` of ours and of the baseline on the seed sets `seeds` names."""
    lines = [f"Table I on seeds {seeds} ({ours['phantom1/static'][2]} trials "
             "per cell and method): success (mean time to image of the imaged trials)", "",
             "| phantom | condition | ours | baseline | lead (points) | paper: ours | paper: N35 |", "|---|---|---|---|---|---|---|"]
    cells = {}
    for phantom in PHANTOMS:
        for cond in CONDITIONS:
            cell = f"{phantom}/{cond}"
            (po, to, n), (pb, tb, _) = ours[cell], base[cell]
            paper = PAPER[cond][PHANTOMS.index(phantom)] if phantom != "spine" else (None, None)
            cells[cell] = {"ours": po, "ours_time_s": to, "baseline": pb, "baseline_time_s": tb, "trials": n,
                           "paper_ours": paper[0], "paper_n35": paper[1]}
            times = [f"{pct(p)} ({t:.1f} s)" if t is not None else pct(p) for p, t in ((po, to), (pb, tb))]
            lines.append(f"| {phantom} | {cond} | {times[0]} | {times[1]} | {100 * (po - pb):+.0f} | {pct(paper[0])} | {pct(paper[1])} |")
    lines.append("")
    for cond in CONDITIONS:
        leads = [100 * (cells[f"{p}/{cond}"]["ours"] - cells[f"{p}/{cond}"]["baseline"]) for p in PHANTOMS]
        lines.append(f"- {cond}: lead over the baseline {min(leads):+.0f} to {max(leads):+.0f} points (phantoms 1-3, spine: "
                     + " / ".join(f"{x:+.0f}" for x in leads) + ")")
    whole = {m: sum(c[m] for c in cells.values()) / len(cells) for m in ("ours", "baseline")}
    lines.append(f"- whole table: ours {100 * whole['ours']:.1f}%, baseline {100 * whole['baseline']:.1f}%; "
                 f"cells >= 90%: ours {sum(c['ours'] >= 0.9 - 1e-9 for c in cells.values())} of {len(cells)}")
    return lines, cells


def main() -> None:
    lines, cells = table(pooled("ours"), pooled("baseline"),
                         f"{SEEDS[0]}-{SEEDS[0] + 29} and {SEEDS[1]}-{SEEDS[1] + 29}")
    (HERE / "table1.md").write_text("\n".join(lines) + "\n")
    (HERE / "table1.json").write_text(json.dumps({"seeds": SEEDS, "ours": "results/fresh_s33/run.sh across",
                                                   "baseline": "results/fresh_s33/run.sh baseline", "cells": cells}, indent=1) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
