"""Session 33: is the eased press (sonobot.agents.ease, session 22, made for the world frame's slide down the dome's
flank) still needed in the surface frame? The centred configuration in the surface frame
(../../surface_s32/tuning/surface.py) with the easer's settings replaced, and (session 34) with the gain across the
array after it where SETTINGS has an "across" key (AcrossConfig fields).

python ease.py SETTINGS PHANTOM COND SEED0 N OUT.json, SETTINGS a JSON object of EaseConfig fields, e.g.
'{"lateral_above": 1.5}', which no lateral command reaches (its norm is at most sqrt 2 of the bound), so the easer
never acts: the SCRIPT of results/track_s23/tuning/weak.sh,
  bash results/track_s23/tuning/weak.sh '{"lateral_above": 1.5}' results/ease_s33/tuning results/ease_s33/tuning/ease.py
  bash results/track_s23/tuning/weak.sh '{"lateral_above": 1.5, "across": {}}' results/ease_s33/tuning \\
      results/ease_s33/tuning/ease.py
  bash results/track_s23/tuning/weak.sh '{"lateral_above": 1.5, "across": {"max_tilt_deg": 8}}' results/ease_s33/tuning \\
      results/ease_s33/tuning/ease.py
(the second: no easer, the gain at its default, 1.6; the third: that gain gated by the contact's tilt, as in
../../across_s33/tuning/tilt.py; pair.sh tags their episodes lateralabove1.5across and lateralabove1.5acrossmaxtiltdeg8)."""
import sys
from pathlib import Path

from sonobot.agents.across import AcrossConfig, AcrossGain
from sonobot.agents.ease import EaseConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import centred, cli  # noqa: E402


def make(settings, phantom, cond):
    """(env, act) of the cell with the easer's settings, and the gain across the array where SETTINGS names it."""
    settings = dict(settings)
    across = settings.pop("across", None)
    extra = () if across is None else (AcrossGain(AcrossConfig(**across)),)
    return centred(phantom, cond, ease=EaseConfig(**settings), extra=extra, force_frame="surface")


if __name__ == "__main__":
    cli(make)
