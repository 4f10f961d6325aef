"""Session 16: session 15's comparison (results/ensemble_s12/compare.py: compare_with_shipped) with the two session-16
policies on the 2x SR model beside the 20-round warm start: its 30-round warm start (run.sh:
runs/general_2x_r30) and the ensemble of it with a seed-1 warm start (results/ensemble_2x_s16/run.sh:
runs/ensemble_2x). Run from the repository root:
python results/dagger30_s16/compare.py > results/dagger30_s16/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import compare_with_shipped  # noqa: E402

if __name__ == "__main__":
    compare_with_shipped({"2x SR, 20 rounds": "results/data2x_s15", "2x SR, 30 rounds": "results/dagger30_s16",
                          "2x SR, ensemble of 30 rounds and seed 1": "results/ensemble_2x_s16"})
