"""Session 32: Table I on the fresh seed set 10000-10029, the centred configuration in the world frame (session 24,
results/motion_s24/centred) and in the surface frame (run.sh 10000; no rule): the cells, the pooled success with its
standard error, the split by the phantom's motion, the cells below 90% and the failures. Run from the repository root:
python results/surface_s32/compare_fresh.py > results/surface_s32/compare_fresh.md"""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("ease_s22_compare_fresh", Path("results/ease_s22/compare_fresh.py").resolve())
fresh = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fresh)

if __name__ == "__main__":
    fresh.print_fresh({"centred, world frame": Path("results/motion_s24/centred"), "centred, surface frame": Path("results/surface_s32")})
