"""Session 31: does a PyBullet camera frame overlap numpy work in a second thread of one process? 20 TinyRenderer
frames at 128 px alone, the numpy work (60 rounds of a 128x128 product, exp and cumsum) alone, then the frames in a
thread while the numpy work runs in the main one; three rounds. python results/gil_s31/gil.py > results/gil_s31/gil.txt"""
import threading
import time

import numpy as np

from sonobot.sim.world import CameraConfig, World, WorldConfig

world = World(WorldConfig(camera=CameraConfig(width=128, height=128)), seed=0)
a = np.random.default_rng(0).random((128, 128), dtype=np.float32)


def numpy_work() -> float:
    t0 = time.perf_counter()
    for _ in range(60):
        a @ a, np.exp(a), np.cumsum(a, 0)
    return time.perf_counter() - t0


def frames(n: int) -> None:
    for _ in range(n):
        world.render()


for _ in range(3):
    t0 = time.perf_counter()
    frames(20)
    t_frames = time.perf_counter() - t0
    t_numpy = numpy_work()
    thread = threading.Thread(target=frames, args=(20,))
    t0 = time.perf_counter()
    thread.start()
    numpy_work()
    thread.join()
    t_both = time.perf_counter() - t0
    print(f"20 frames {t_frames * 1e3:.1f} ms, numpy {t_numpy * 1e3:.1f} ms, both at once (frames in a thread) {t_both * 1e3:.1f} ms")
