"""Session 17: session 16's comparison (results/ensemble_s12/compare.py: compare_with_shipped) with
the two session-17 ensembles on the 2x SR model: of the two 30-round warm starts, seeds 0 and 1
(results/ensemble_2x_s16/pair30.sh: runs/ensemble_2x_r30), and of all four warm starts, seeds 0
and 1 with 20 and 30 rounds (run.sh: runs/ensemble4_2x). Run from the repository root:
python results/ensemble4_s17/compare.py > results/ensemble4_s17/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import compare_with_shipped  # noqa: E402

COLUMNS = {"2x SR, 30 rounds": "results/dagger30_s16",
           "2x SR, ensemble of 30 rounds and seed 1": "results/ensemble_2x_s16",
           "2x SR, ensemble of two 30-round": "results/ensemble_2x_s16/pair30",
           "2x SR, ensemble of all four": "results/ensemble4_s17"}
"""The policy columns, by name: the folder of their Table I outputs (session 18's comparison adds one)."""

if __name__ == "__main__":
    compare_with_shipped(COLUMNS)
