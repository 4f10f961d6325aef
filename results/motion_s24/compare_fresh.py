"""Session 24: Table I on the fresh seed set 10000-10029, the eased press and the centring on motion v1 (sessions 22
and 23) and on motion v2 (run.sh CONFIG 10000; no rule): the cells, the pooled success with its standard error, the
split by the phantom's motion, the cells below 90% and the failures. Run from the repository root:
python results/motion_s24/compare_fresh.py > results/motion_s24/compare_fresh.md"""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("ease_s22_compare_fresh", Path("results/ease_s22/compare_fresh.py").resolve())
fresh = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fresh)

if __name__ == "__main__":
    fresh.print_fresh({"eased, motion v1": Path("results/ease_s22/fresh/swept"), "centred, motion v1": Path("results/track_s23/fresh"),
                       "eased, motion v2": Path("results/motion_s24/eased"), "centred, motion v2": Path("results/motion_s24/centred")})
