"""Session 29 scratch: the eased press of the centred configuration (../../track_s23/tuning/centred.py) with other
EaseConfig settings, chiefly a higher `still_speed_mm_s`, so that it also eases the press while the probe chases the
target at the lateral bound, not only while it is stuck. results/far_s29/far.txt: in the dome's interference-moved
misses the policy commands towards the target at 0.85 of the bound for most of the episode and the probe, pressed at
6-14 N, moves at about 15 mm/s in contact (half the 3 cm/s limit) while the target gets away.

python chase.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS EaseConfig fields (JSON), the SCRIPT of
results/track_s23/tuning/pair.sh."""
import sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402
from sonobot.agents.ease import EaseConfig  # noqa: E402

cli(lambda settings, phantom, cond: centred(phantom, cond, ease=EaseConfig(**settings)))
