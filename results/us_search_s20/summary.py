"""The table of docs/results.md ("A search on the US similarity"): every spine.json of the
session-20 runs (run.sh, run2.sh, run3.sh), by version and seed set, with the pooled rates.
Run from the repository root: python results/us_search_s20/summary.py"""

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
VERSIONS = {"1": HERE / "seed", "2": HERE / "v2_seed", "3": HERE / "v3_seed"}
"""Each version's run folders, as a path prefix completed by the seed."""
SEEDS = (3000, 4000, 5000, 6000, 7000, 8000)
SEARCHED = "not retrained + US search"


def spine_summary(prefix: Path, seed: int) -> dict | None:
    """The spine.json of the run folder `prefix` + `seed` (None if it did not run)."""
    path = prefix.with_name(f"{prefix.name}{seed}") / "spine.json"
    return json.loads(path.read_text()) if path.exists() else None


def successes(row: dict) -> int:
    """Successful episodes of one row of a spine.json."""
    return round(row["success_rate"] * row["episodes"])


def main(versions: dict = VERSIONS, seeds: tuple = SEEDS) -> None:
    """Print the table of `versions` (name: folder prefix) over the seed sets `seeds`."""
    print("| version | " + " | ".join(f"{s}-{s + 49}" for s in seeds) + " | pooled |")
    print("|---|" + "---|" * (len(seeds) + 1))
    alone = {}
    for version, prefix in versions.items():
        cells, ok, on, n = [], 0, 0, 0
        for seed in seeds:
            summary = spine_summary(prefix, seed)
            if summary is None:
                cells.append("—")
                continue
            alone.setdefault(seed, summary["not retrained"])
            s = summary[SEARCHED]
            k = s["episodes"]
            ok, on, n = ok + successes(s), on + round(s["on_target_rate"] * k), n + k
            cells.append(f"{100 * s['success_rate']:.0f}% ({100 * s['on_target_rate']:.0f}%)")
        pooled = f"{100 * ok / n:.1f}% ({100 * on / n:.1f}%) of {n}" if n else "—"
        print(f"| {version} | " + " | ".join(cells) + f" | {pooled} |")
    cells = [f"{100 * alone[s]['success_rate']:.0f}%" if s in alone else "—" for s in seeds]
    k = sum(alone[s]["episodes"] for s in alone)
    ok = sum(successes(alone[s]) for s in alone)
    print("| the policy alone | " + " | ".join(cells) + f" | {100 * ok / k:.1f}% of {k} |")


if __name__ == "__main__":
    main()
