"""Session 29 scratch: the policy's own lateral command low-passed while the probe touches (a first-order filter,
a <- BETA·a_prev + (1 - BETA)·a, reset to the raw command whenever the probe is off the surface), under the centred
configuration's finishers (../../track_s23/tuning/centred.py). Session 23 found the probe on the moving phantom 2
behind the target by ~0.2 s of its motion (2.6 mm) with 4.1-4.3 mm of scatter beside the lag; this trades scatter
for lag.

python smooth.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS {"beta": B} (JSON); the SCRIPT of
results/track_s23/tuning/pair.sh, e.g. bash results/track_s23/tuning/pair.sh '{"beta": 0.5}' phantom2 moved 9000
results/smooth_s29/tuning/episodes results/smooth_s29/tuning/smooth.py"""
import sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402


def low_passed(act, beta):
    """`act` with its lateral command low-passed by `beta` while the probe touches."""
    state = {"prev": None}

    def filtered(obs, info=None):
        a = np.array(act(obs, info), dtype=np.float32)
        if info is None or not info.get("in_contact") or state["prev"] is None:
            state["prev"] = a[:2].copy()
            return a
        a[:2] = state["prev"] = beta * state["prev"] + (1.0 - beta) * a[:2]
        return a
    return filtered


if __name__ == "__main__":
    cli(lambda settings, phantom, cond: centred(phantom, cond, wrap=lambda act: low_passed(act, float(settings["beta"]))))
