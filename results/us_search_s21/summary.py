"""The tables of docs/results.md ("A search on the US similarity"): session 20's versions 1-3
and session 21's versions 4 and 5 (run4.sh, run5.sh) by seed set with the pooled rates; then
versions 4 and 5's time to image, efficiency, force while imaging and safety stops per set,
and each one's comparison with the version before on the sets both ran.
Run from the repository root: python results/us_search_s21/summary.py"""

import importlib.util
from pathlib import Path

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("summary_s20", HERE.parent / "us_search_s20" / "summary.py")
s20 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(s20)

VERSIONS = {**s20.VERSIONS, "4": HERE / "v4_seed", "5": HERE / "v5_seed"}
SEEDS = s20.SEEDS + (10000, 11000, 12000, 13000)


def searched(version: str, seed: int) -> dict | None:
    """The search row of `version`'s spine.json on the seed set `seed` (None if it did not run)."""
    summary = s20.spine_summary(VERSIONS[version], seed)
    return None if summary is None else summary[s20.SEARCHED]


def details(version: str) -> None:
    """`version`'s figures per seed set, and its successes against the version before's."""
    print(f"\n| version {version} | time to image (s) | efficiency | force while imaging (N) | safety stops |")
    print("|---|---|---|---|---|")
    for seed in SEEDS:
        s = searched(version, seed)
        if s is not None:
            print(f"| {seed}-{seed + 49} | {s['time_to_image_s']:.1f} | {s['efficiency_mean']:.2f} | {s['force_mean']:.1f} "
                  f"| {s['safety_violations']} of {s['episodes']} |")
    before = str(int(version) - 1)
    both = [(searched(before, seed), searched(version, seed)) for seed in SEEDS]
    both = [(a, b) for a, b in both if a is not None and b is not None]
    if not both:
        return
    n = sum(a["episodes"] for a, _ in both)
    k0, k1 = (sum(s20.successes(r) for r in rows) for rows in zip(*both))
    print(f"\npaired, the {len(both)} sets both versions ran: version {before} {k0} of {n}, version {version} {k1} of {n}")


if __name__ == "__main__":
    s20.main(VERSIONS, SEEDS)
    details("4")
    details("5")
