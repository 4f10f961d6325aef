"""Session 23: Table I on the fresh seed set 10000-10029 of session 22's three runs (results/ease_s22/fresh) and of the
best of them with the centring by the US image added (run_fresh.sh): the cells, the pooled success with its standard
error, the split by the phantom's motion, the cells below 90% and the failures. Run from the repository root:
python results/track_s23/compare_fresh.py > results/track_s23/compare_fresh.md"""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("ease_s22_compare_fresh", Path("results/ease_s22/compare_fresh.py").resolve())
fresh = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fresh)

if __name__ == "__main__":
    folders = {name: fresh.run_one.HERE / "fresh" / which for name, which in fresh.RUNS.items()}
    fresh.print_fresh({**folders, "with the gated sweep, the eased press and the centring": Path("results/track_s23/fresh")})
