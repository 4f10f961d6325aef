"""Session 18: session 17's comparison (results/ensemble_s12/compare.py: compare_with_shipped) with
the ensemble of the three 30-round warm starts on the 2x SR model, seeds 0, 1 and 2 (run.sh:
runs/ensemble3_2x_r30). Run from the repository root:
python results/ensemble3_s17/compare.py > results/ensemble3_s17/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import compare_with_shipped  # noqa: E402

if __name__ == "__main__":
    compare_with_shipped({"2x SR, 30 rounds": "results/dagger30_s16",
                          "2x SR, ensemble of two 30-round": "results/ensemble_2x_s16/pair30",
                          "2x SR, ensemble of all four": "results/ensemble4_s17",
                          "2x SR, ensemble of three 30-round": "results/ensemble3_s17"})
