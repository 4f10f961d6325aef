"""Session 32: Table I on the fresh seed set 10000-10029, the centred configuration in the world frame (session 24), in
the surface frame (results/surface_s32) and with the gain across the array (run.sh 10000; no rule). Run from the
repository root: python results/across_s32/compare_fresh.py > results/across_s32/compare_fresh.md"""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("ease_s22_compare_fresh", Path("results/ease_s22/compare_fresh.py").resolve())
fresh = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fresh)

if __name__ == "__main__":
    fresh.print_fresh({"centred, world frame": Path("results/motion_s24/centred"), "centred, surface frame": Path("results/surface_s32"),
                       "and the gain across the array": Path("results/across_s32")})
