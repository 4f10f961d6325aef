"""python rate.py MODE PHANTOM COND SEED0 N OUT.json : session 23's best measured configuration (runs/ensemble3_sweep_still
with the centring by the US image and the eased press) on N seeded Table I episodes, with the env options of MODE
(JSON, e.g. {"agent_hz": 20}: the policy acts twice as often; {} is the configuration as reported; a "policy" entry
names another policy folder to act with, results/motion2_s27/tuning/batch.sh).

The policy's action is a desired contact force, which means the same at any agent rate; at 20 Hz the camera frame it
acts on is 50 ms old instead of 100 ms. Every time-based setting (the success hold, the episode's 20 s, the sweep's gate,
the easer's window) is in seconds, so it is unchanged."""
import json, sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "track_s23" / "tuning"))
from centred import block, centred  # noqa: E402

mode, phantom, cond, seed0, n, out = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
env, act = centred(phantom, cond, **mode)
print(json.dumps(mode), phantom, cond, seed0, block(env, act, seed0, n, out), "/", n, flush=True)
