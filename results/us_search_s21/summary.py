"""The tables of docs/results.md ("A search on the US similarity"): session 20's versions 1-3
and session 21's version 4 (run4.sh) by seed set with the pooled rates; then version 4's
time to image, efficiency, force while imaging and safety stops per set, and its paired
comparison with version 3 on the sets both ran.
Run from the repository root: python results/us_search_s21/summary.py"""

import importlib.util
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("summary_s20", HERE.parent / "us_search_s20" / "summary.py")
s20 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(s20)

VERSIONS = {**s20.VERSIONS, "4": HERE / "v4_seed"}
SEEDS = s20.SEEDS + (10000, 11000)


def searched(version: str, seed: int) -> dict | None:
    """The search row of `version`'s spine.json on the seed set `seed` (None if it did not run)."""
    prefix = VERSIONS[version]
    path = prefix.with_name(f"{prefix.name}{seed}") / "spine.json"
    return json.loads(path.read_text())[s20.SEARCHED] if path.exists() else None


def details() -> None:
    print("\n| version 4 | time to image (s) | efficiency | force while imaging (N) | safety stops |")
    print("|---|---|---|---|---|")
    for seed in SEEDS:
        s = searched("4", seed)
        if s is not None:
            print(f"| {seed}-{seed + 49} | {s['time_to_image_s']:.1f} | {s['efficiency_mean']:.2f} | {s['force_mean']:.1f} "
                  f"| {s['safety_violations']} of {s['episodes']} |")
    both = [(searched("3", seed), searched("4", seed)) for seed in SEEDS]
    both = [(a, b) for a, b in both if a is not None and b is not None]
    n = sum(a["episodes"] for a, _ in both)
    k3, k4 = (sum(round(r["success_rate"] * r["episodes"]) for r in rows) for rows in zip(*both))
    print(f"\npaired, the {len(both)} sets both versions ran: version 3 {k3} of {n}, version 4 {k4} of {n}")


if __name__ == "__main__":
    s20.main(VERSIONS, SEEDS)
    details()
