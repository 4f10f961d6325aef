"""Session 32: the centred configuration in the surface frame with the gain across the array (run.sh) against it
without (results/surface_s32), and the world frame (results/motion_s24/centred) for reference, seeds 5000, 6000, 7000
and 8000 (motion v2): Table I per seed set, run.sh's rule (the lead on the moving cells with the standard error of the
difference; the whole table per seed set), the lead by motion and by phantom, the cells below 90%, the failures and the
gaps to the depth-camera baseline. Run from the repository root:
python results/across_s32/compare.py > results/across_s32/compare.md"""

import importlib.util
from pathlib import Path

# the surface frame's compare.py (its folders and helpers), under another name
_spec = importlib.util.spec_from_file_location("surface_s32_compare", Path("results/surface_s32/compare.py").resolve())
surface = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(surface)
ACROSS = "centred, surface frame, gain across the array"
FOLDERS = {**surface.FOLDERS, ACROSS: {s: Path("results/across_s32") for s in surface.SEEDS}}

if __name__ == "__main__":
    surface.compare(FOLDERS, surface.SURFACE, ACROSS, "the gain across the array against the surface frame without it",
                    rule_conditions=surface.swept.MOTIONS["moving phantom (moved, interference-moved)"])
