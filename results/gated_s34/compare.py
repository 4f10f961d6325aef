"""Session 34: "gated" (the best configuration by the rules without the eased press, its gain across the array gated
by the contact's tilt; run.sh) against "across", the best by the rules (results/across_s32), with the surface frame
without the gain (results/surface_s32) for reference, seeds 5000, 6000, 7000 and 8000 (motion v2): Table I per seed
set, run.sh's rule (the lead on the moving cells with the standard error of the difference; the whole table per seed
set), the lead by motion and by phantom, the cells below 90%, the failures and the gaps to the depth-camera baseline.
Run from the repository root: python results/gated_s34/compare.py > results/gated_s34/compare.md"""

import importlib.util
from pathlib import Path

# the gain's compare.py (its folders, and the surface frame's compare() it loads), under another name
_spec = importlib.util.spec_from_file_location("across_s32_compare", Path("results/across_s32/compare.py").resolve())
across = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(across)
surface = across.surface
GATED = "surface frame, gated gain, no eased press"
FOLDERS = {surface.SURFACE: surface.FOLDERS[surface.SURFACE], across.ACROSS: across.FOLDERS[across.ACROSS],
           GATED: {s: Path("results/gated_s34/gated") for s in surface.SEEDS}}

if __name__ == "__main__":
    surface.compare(FOLDERS, across.ACROSS, GATED, "the gated gain without the eased press against the best by the rules",
                    rule_conditions=surface.swept.MOTIONS["moving phantom (moved, interference-moved)"])
