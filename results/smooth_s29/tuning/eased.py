"""Session 29 scratch: how often the eased press acts, and the policy's mean |lateral command| in contact, with and
without smooth.py's filter, on episodes of one cell (python eased.py BETA PHANTOM COND SEED...; BETA 0: no filter)."""
import sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from centred import centred  # noqa: E402
from smooth import low_passed  # noqa: E402
from sonobot.agents.ease import PressEaser  # noqa: E402
from sonobot.evaluation import run_episode  # noqa: E402

log = []
call = PressEaser.__call__


def counted(self, action, info):
    out = call(self, action, info)
    if info is not None and info.get("in_contact"):
        log.append((self.eased, float(np.max(np.abs(action[:2])))))
    return out


PressEaser.__call__ = counted
beta, phantom, cond, seeds = float(sys.argv[1]), sys.argv[2], sys.argv[3], [int(s) for s in sys.argv[4:]]
env, act = centred(phantom, cond, wrap=(lambda a: low_passed(a, beta)) if beta > 0 else None)
for seed in seeds:
    log.clear()
    r = run_episode(env, act, seed)
    e = np.array(log) if log else np.zeros((0, 2))
    print(f"beta {beta} seed {seed} success {r.success} contact steps {len(e)} eased {int(e[:, 0].sum()) if len(e) else 0} "
          f"mean max|lateral| {e[:, 1].mean() if len(e) else float('nan'):.2f} final offset {r.final_offset_mm:.1f} mm", flush=True)
