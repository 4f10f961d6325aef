"""Session 32: the centred configuration (../../track_s23/tuning/centred.py) with the desired force in the
surface's frame (`ScanConfig.force_frame`, sonobot.control.surface): the press along the contact normal estimated
from the measured force, the lateral command along the slope.

python surface.py SETTINGS PHANTOM COND SEED0 N OUT.json : SETTINGS env options (JSON), e.g. {"force_frame":
"surface"}; the SCRIPT of results/track_s23/tuning/pair.sh."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402

if __name__ == "__main__":
    cli(lambda settings, phantom, cond: centred(phantom, cond, **settings))
