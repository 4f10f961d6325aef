"""Session 28 scratch: the policy's own lateral command scaled by BOOST while the probe touches, under the centred
configuration's finishers (../../track_s23/tuning/centred.py: the centrer's and the easer's terms are not scaled).
Session 23 scaled it without the centring (phantom 2 moved 54 and 54 against 52 of 60); in the far misses the probe in
contact moves ~8 mm/s while the phantom moves 12-14 mm/s under it (trace.py phantom2 interference-moved 9047 5 '{}'
world).

python boost.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS {"boost": B} (JSON), as esc.py (SCRIPT of batch.sh)."""
import sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402


def boosted(act, boost):
    """`act` with its lateral command scaled by `boost` while the probe touches."""
    def scaled(obs, info=None):
        a = np.array(act(obs, info), dtype=np.float32)
        if info is not None and info.get("in_contact"):
            a[:2] = np.clip(a[:2] * boost, -1.0, 1.0)
        return a
    return scaled


cli(lambda settings, phantom, cond: centred(phantom, cond, wrap=lambda act: boosted(act, float(settings["boost"]))))
