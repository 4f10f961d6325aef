"""python runv5.py SEEDS N '{"peak": .., "xfloor": ..}': the prototype of v5.py on the spine
(SEEDS and N as in ../runv4.py)."""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]  # runv4.py; v5.py (both in /tmp/land/ when it ran)
from runv4 import main  # noqa: E402
from v5 import V5  # noqa: E402

if __name__ == "__main__":
    main(lambda config, opts: V5(config, **opts))
