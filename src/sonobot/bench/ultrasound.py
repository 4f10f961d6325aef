"""``sonobot bench ultrasound``: time of one B-mode frame and of one MI evaluation (128x128).

Both are medians over every frame of `--repeats` passes through `--frames` varied probe
poses (lateral offsets up to 20 mm, tilts up to 10 degrees, forces 1-12 N) on each built-in
phantom; ``image_ms`` and ``mi_ms`` are those of phantom1 (the per-phantom figures are in
``by_phantom``). The goal is image + MI <= 2 ms on one core.

Single thread: OpenBLAS/OpenMP read their thread count when numpy loads, which happens
before this module runs, so the measurement runs in a child process started with
``OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=MKL_NUM_THREADS=1``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time

import numpy as np

from sonobot.utils.timing import add_bench_arguments, machine, write_json

THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
PHANTOM_NAMES = ("phantom1", "phantom2", "phantom3", "spine")


def add_arguments(parser) -> None:
    add_bench_arguments(parser, default_repeats=3)
    parser.add_argument(
        "--frames", type=int, default=200, help="probe poses per pass (>= 200 for the reported medians)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the poses and of the speckle")


def _poses(phantom: str, n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, float]]:
    """n (pose, force) pairs around the target: lateral +-20 mm, elevation +-5 mm, tilt <= 10 deg."""
    from scipy.spatial.transform import Rotation

    from sonobot.ultrasound.simulator import pose_matrix
    from sonobot.ultrasound.templates import pressed_pose

    out = []
    for _ in range(n):
        force = float(rng.uniform(1.0, 12.0))
        base = pressed_pose(phantom, force, dx=rng.uniform(-0.02, 0.02), dy=rng.uniform(-0.005, 0.005))
        axis = rng.normal(size=3)
        tilt = Rotation.from_rotvec(axis / np.linalg.norm(axis) * math.radians(rng.uniform(0.0, 10.0))).as_matrix()
        out.append((pose_matrix(base[:3, 3], base[:3, :3] @ tilt), force))
    return out


def measure(frames: int, repeats: int, seed: int) -> dict:
    """Median milliseconds per frame of image() and of TemplateMatcher.similarity() per phantom."""
    from sonobot.ultrasound.similarity import TemplateMatcher
    from sonobot.ultrasound.simulator import UltrasoundSimulator
    from sonobot.ultrasound.templates import template

    rng = np.random.default_rng(seed)
    result = {}
    for name in PHANTOM_NAMES:
        sim = UltrasoundSimulator(name, seed=seed)
        matcher = TemplateMatcher(template(name, sim.config, seed=seed))
        contact = np.ones(sim.config.contact_rays, dtype=bool)
        poses = _poses(name, frames, rng)
        out = np.empty(sim.config.image_shape, dtype=np.uint8)
        image_s, mi_s = [], []
        sim.image(poses[0][0], contact, poses[0][1], out=out)  # warm-up
        for _ in range(repeats):
            for pose, force in poses:
                t0 = time.perf_counter()
                sim.image(pose, contact, force, out=out)
                t1 = time.perf_counter()
                matcher.similarity(out)
                t2 = time.perf_counter()
                image_s.append(t1 - t0)
                mi_s.append(t2 - t1)
        result[name] = {"image_ms": float(np.median(image_s) * 1e3), "mi_ms": float(np.median(mi_s) * 1e3)}
    return result


def _child() -> None:
    """Entry of the single-threaded child: arguments frames, repeats, seed; prints JSON."""
    frames, repeats, seed = (int(v) for v in sys.argv[1:4])
    print(json.dumps(measure(frames, repeats, seed)))


def run(args) -> int:
    frames, repeats = int(args.frames), int(args.repeats)
    if frames < 1 or repeats < 1:
        raise ValueError(f"--frames and --repeats must be >= 1, got {frames} and {repeats}")
    env = dict(os.environ, **{v: "1" for v in THREAD_VARS})
    code = "from sonobot.bench.ultrasound import _child; _child()"
    proc = subprocess.run(
        [sys.executable, "-c", code, str(frames), str(repeats), str(int(args.seed))],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode != 0:
        print(proc.stderr, file=sys.stderr)
        return proc.returncode
    by_phantom = json.loads(proc.stdout.strip().splitlines()[-1])
    shape = "x".join(str(n) for n in _default_shape())
    print(f"ultrasound bench ({shape}, 1 thread, {frames} poses x {repeats} passes, medians)")
    print(f"{'phantom':<12}{'image ms':>10}{'MI ms':>10}{'total ms':>10}")
    for name, r in by_phantom.items():
        print(f"{name:<12}{r['image_ms']:>10.3f}{r['mi_ms']:>10.3f}{r['image_ms'] + r['mi_ms']:>10.3f}")
    main = by_phantom["phantom1"]
    result = {
        "image_ms": round(main["image_ms"], 4),
        "mi_ms": round(main["mi_ms"], 4),
        "image_shape": list(_default_shape()),
        "frames": frames * repeats,
        "threads": 1,
        "by_phantom": {k: {m: round(v, 4) for m, v in r.items()} for k, r in by_phantom.items()},
        "machine": machine(),
    }
    print(f"image + MI (phantom1): {main['image_ms'] + main['mi_ms']:.3f} ms  (goal <= 2 ms)")
    write_json(args.json, result)
    return 0


def _default_shape() -> tuple[int, int]:
    from sonobot.ultrasound.config import UltrasoundConfig

    return UltrasoundConfig().image_shape
