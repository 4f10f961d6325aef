"""Session 33: the gain across the array (../../across_s32/tuning/across.py) gated by the tilt of the contact normal
read from the measured force (AcrossConfig.max_tilt_deg), on the centred configuration in the surface frame.

python tilt.py SETTINGS PHANTOM COND SEED0 N OUT.json, SETTINGS a JSON object of AcrossConfig fields: the SCRIPT of
results/track_s23/tuning/pair.sh and weak.sh, e.g.
  bash results/track_s23/tuning/weak.sh '{"gain": 1.6, "max_tilt_deg": 8}' results/across_s33/tuning \\
      results/across_s33/tuning/tilt.py
and for another tilt on one cell
  for s in 9000 9030; do bash results/track_s23/tuning/pair.sh '{"gain": 1.6, "max_tilt_deg": 6}' phantom3 \\
      interference-moved $s results/across_s33/tuning/episodes results/across_s33/tuning/tilt.py; done
then python results/rate_s26/tuning/summary.py results/across_s33/tuning > results/across_s33/tuning/summary.txt"""
import sys
from pathlib import Path

# results/ease_s33/tuning/ease.py's make: the centred configuration in the surface frame with the gain across the array
# after the easer (here at its defaults)
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "ease_s33" / "tuning"))
from ease import make  # noqa: E402
from centred import cli  # noqa: E402  (ease.py puts track_s23/tuning on the path)

if __name__ == "__main__":
    cli(lambda settings, phantom, cond: make({"across": settings}, phantom, cond))
