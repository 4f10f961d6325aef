"""Session 32: the centred configuration in the surface frame (../../surface_s32/tuning/surface.py) with the policy's
command across the probe's array times G in contact (sonobot.agents.across, after the easer).

python across.py '{"g": G}' PHANTOM COND SEED0 N OUT.json : the SCRIPT of results/track_s23/tuning/pair.sh, e.g.
  for g in 1.3 1.6 2.2; do for s in 9000 9030; do bash results/track_s23/tuning/pair.sh "{\"g\": $g}" phantom2 \
      interference-moved $s results/across_s32/tuning/episodes results/across_s32/tuning/across.py; done; done
and with g 1.6 also on phantom2 moved and phantom3 interference-moved; then
  python results/rate_s26/tuning/summary.py results/across_s32/tuning > results/across_s32/tuning/summary.txt"""
import sys
from pathlib import Path

# results/ease_s33/tuning/ease.py's make: the centred configuration in the surface frame with the gain across the array
# after the easer (here at its defaults)
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "ease_s33" / "tuning"))
from ease import make  # noqa: E402
from centred import cli  # noqa: E402  (ease.py puts track_s23/tuning on the path)

if __name__ == "__main__":
    cli(lambda settings, phantom, cond: make({"across": {"gain": settings["g"]}}, phantom, cond))
