"""Session 15: Table I (ours, success per cell) of the general policy's warm start on the SR model
trained on twice the episodes (policy.sh: runs/general_2x), beside the shipped general policy and
the shipped ensemble, on the seed sets measured so far, from the committed JSONs; then the pooled
figures and the gaps to session 9's baseline under interference (seeds 5000-5029). Run from the
repository root: python results/data2x_s15/compare.py > results/data2x_s15/compare.md"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ensemble_s12"))
from compare import compare_with_shipped  # noqa: E402

if __name__ == "__main__":
    compare_with_shipped({"general on 2x SR data": "results/data2x_s15"})
