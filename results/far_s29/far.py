"""Session 29: in the far misses of the three weakest Table I cells, does the policy command towards the target?

For each episode given, every agent step with the probe in contact and more than FAR mm (default 10) from the target
(horizontal): the cosine between the policy's own lateral command (the ensemble's mean action, before the finishers
of ../track_s23/tuning/centred.py) and the direction from the probe to the target, and the command's size (fraction
of the 15 N bound). Printed per episode, then pooled.

python results/far_s29/far.py PHANTOM COND SEED... [--far MM]"""
import sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "track_s23" / "tuning"))
from centred import centred  # noqa: E402
from sonobot.evaluation import run_episode  # noqa: E402

args = sys.argv[1:]
far = float(args[args.index("--far") + 1]) if "--far" in args else 10.0
args = args[:args.index("--far")] if "--far" in args else args
phantom, cond, seeds = args[0], args[1], [int(s) for s in args[2:]]
rows = []


def recorded(act):
    """`act`, recording (cosine to the target, size) of its lateral command at far steps in contact."""
    def rec(obs, info=None):
        action = act(obs, info)
        a = np.asarray(action, dtype=float)
        if info is not None and info.get("in_contact"):
            to_target = (np.asarray(info["target_position"]) - np.asarray(info["probe_position"]))[:2] * 1e3
            d, size = float(np.linalg.norm(to_target)), float(np.linalg.norm(a[:2]))
            if d > far:
                rows.append((float(a[:2] @ to_target) / (d * size) if size > 0 else 0.0, size, d))
        return action  # as the policy gave it (float32): a float64 copy changes the episode
    return rec


env, act = centred(phantom, cond, wrap=recorded)
pooled = []
for seed in seeds:
    rows.clear()
    r = run_episode(env, act, seed)
    c = np.array(rows).reshape(-1, 3)
    pooled.append(c)
    if len(c):
        print(f"{phantom} {cond} {seed} success {r.success} far contact steps {len(c)}: cosine median {np.median(c[:, 0]):+.2f}, "
              f"> 0.7 in {np.mean(c[:, 0] > 0.7):.0%}; |command| median {np.median(c[:, 1]):.2f}; offset median {np.median(c[:, 2]):.0f} mm",
              flush=True)
    else:
        print(f"{phantom} {cond} {seed} success {r.success} far contact steps 0", flush=True)
c = np.concatenate(pooled) if pooled else np.zeros((0, 3))
if len(c):
    print(f"pooled: {len(c)} steps, cosine median {np.median(c[:, 0]):+.2f}, > 0.7 in {np.mean(c[:, 0] > 0.7):.0%}, < 0 in "
          f"{np.mean(c[:, 0] < 0):.0%}; |command| median {np.median(c[:, 1]):.2f}, < 0.2 in {np.mean(c[:, 1] < 0.2):.0%}")
