"""Session 24: the moving model alone, 500 seeded 20-s episodes at 240 Hz, version 1 (sonobot.sim.motion at commit
844eece, read from git) against version 2 (the working tree): how many episodes hold a jump (a physics step that moves
the phantom more than 0.5 mm; the fastest shift moves it 0.38 mm), their median and largest size, the largest step
otherwise, how far from rest the phantom gets and how often beyond drift_radius. Run from the repository root:
python results/motion_s24/diag/jumps.py > results/motion_s24/diag/jumps.txt"""

import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, "src")


def load_v1():
    source = subprocess.run(["git", "show", "844eece:src/sonobot/sim/motion.py"], capture_output=True, text=True, check=True).stdout
    path = Path(tempfile.mkdtemp()) / "motion_v1.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("motion_v1", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def stats(module, episodes=500, seconds=20.0, dt=1 / 240):
    m = module.PhantomMotion(module.MotionConfig(kind="moving"), dt)
    jumps, with_jump, smooth_max, radii = [], 0, 0.0, []
    for seed in range(episodes):
        m.reset(np.random.default_rng(seed))
        xy = np.array([m.step()[:2].copy() for _ in range(int(round(seconds / dt)))])
        steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
        big = steps[steps > 0.5e-3]
        jumps += big.tolist()
        with_jump += big.size > 0
        smooth_max = max(smooth_max, float(steps[steps <= 0.5e-3].max()))
        radii.append(np.linalg.norm(xy[::24], axis=1))
    r = np.concatenate(radii)
    radius = module.MotionConfig().drift_radius
    line = f"{100 * with_jump / episodes:.0f}% of {episodes} episodes hold a jump"
    if jumps:
        line += f" ({len(jumps)} jumps, median {1e3 * np.median(jumps):.1f} mm, largest {1e3 * max(jumps):.1f} mm)"
    return (line + f"; largest other step {1e3 * smooth_max:.2f} mm; farthest from rest {1e3 * r.max():.1f} mm; "
            f"beyond drift_radius ({1e3 * radius:.0f} mm) {100 * (r > radius + 0.5e-3).mean():.1f}% of the time (every 0.1 s)")


if __name__ == "__main__":
    import sonobot.sim.motion as v2

    print("version 1:", stats(load_v1()))
    print("version 2:", stats(v2))
