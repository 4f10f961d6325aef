"""Session 18: session 17's comparison (results/ensemble4_s17/compare.py) with a column for the
ensemble of the three 30-round warm starts on the 2x SR model, seeds 0, 1 and 2 (run.sh:
runs/ensemble3_2x_r30). Run from the repository root:
python results/ensemble3_s17/compare.py > results/ensemble3_s17/compare.md"""

import runpy
from pathlib import Path

if __name__ == "__main__":
    s17 = runpy.run_path(str(Path(__file__).resolve().parent.parent / "ensemble4_s17" / "compare.py"))
    s17["compare_with_shipped"]({**s17["COLUMNS"], "2x SR, ensemble of three 30-round": "results/ensemble3_s17"})
