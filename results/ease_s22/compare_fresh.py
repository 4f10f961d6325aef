"""Session 22: Table I on the fresh seed set 10000-10029 (run_fresh.sh) of the plain shipped
ensemble, with the eased press, and with session 19's gated sweep and the eased press: the cells,
the pooled success with its standard error, the split by the phantom's motion, the cells below 90%
and the failures. Run from the repository root:
python results/ease_s22/compare_fresh.py > results/ease_s22/compare_fresh.md"""

import importlib.util
from pathlib import Path

# this folder's compare.py and the helpers it imports (see compare_swept.py)
_spec = importlib.util.spec_from_file_location("ease_s22_compare", Path(__file__).resolve().parent / "compare.py")
run_one = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(run_one)
from compare import failure_line, pooled, pooled_se  # noqa: E402  (session 12's, on the path compare.py set)
from motion_split import MOTIONS  # noqa: E402

SEED = 10000
RUNS = {"ensemble": "plain", "with the eased press": "eased", "with the gated sweep and the eased press": "swept"}

def print_fresh(folders):
    """Table I of seeds SEED.. for each entry of `folders` (name -> the folder holding its
    seedSEED/ output), then per entry its pooled success, the split by motion, its cells below 90%
    and its failures."""
    cells = {name: run_one.table(f / f"seed{SEED}/robustness.json") for name, f in folders.items()}
    run_one.show(f"Seeds {SEED}-{SEED + 29}", cells)
    print()
    for name, c in cells.items():
        split = "; ".join(f"{m.split(' (')[0]} {pooled({k: v for k, v in c.items() if k.split('/')[1] in conds}):.1f}%"
                          for m, conds in MOTIONS.items())
        weak = ", ".join(f"{k} {100 * v:.0f}%" for k, v in c.items() if v < 0.9 - 1e-9) or "none"
        print(f"- {name}: {pooled(c):.1f}% ± {pooled_se(c):.1f} of {30 * len(c)} episodes ({split}); cells below 90%: {weak}; "
              f"failures: {failure_line(folders[name] / f'seed{SEED}' / 'robustness_episodes.csv')}")


if __name__ == "__main__":
    print_fresh({name: run_one.HERE / "fresh" / which for name, which in RUNS.items()})
