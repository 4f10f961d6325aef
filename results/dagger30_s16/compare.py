"""Session 16: session 15's comparison (results/data2x_s15/compare.py) with the two session-16
policies on the 2x SR model beside the 20-round warm start: its 30-round warm start (run.sh:
runs/general_2x_r30) and the ensemble of it with a seed-1 warm start (results/ensemble_2x_s16/run.sh:
runs/ensemble_2x). Run from the repository root:
python results/dagger30_s16/compare.py > results/dagger30_s16/compare.md"""

import importlib.util
from pathlib import Path

# loaded under its own name: it imports session 12's module, which is also called compare
spec = importlib.util.spec_from_file_location("compare_s15", Path(__file__).resolve().parent.parent / "data2x_s15" / "compare.py")
s15 = importlib.util.module_from_spec(spec)
spec.loader.exec_module(s15)

if __name__ == "__main__":
    s15.compare({"2x SR, 20 rounds": "results/data2x_s15", "2x SR, 30 rounds": "results/dagger30_s16",
                 "2x SR, ensemble of 30 rounds and seed 1": "results/ensemble_2x_s16"})
