"""``sonobot bench env``: environment steps per second (F2D, default 10 Hz agent rate).

``steps_per_s``: one process at 64/128/256 px; ``steps_per_s_2proc``: a 2-process
SubprocVecEnv at 128 px (total steps/s); ``overhead_ratio``: env step time divided by the
raw cost of the same step (the physics steps with their torque computation, and one
camera frame), i.e. what the controller chain, US image, similarity and bookkeeping add.
Random F2D actions from a seeded generator; the probe descends onto the phantom, so
steps with contact and US images are included.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

from sonobot.utils.timing import add_bench_arguments, machine, median_seconds, write_json

ENV_ID = "sonobot/UltrasoundScan-v0"
ACTION = np.array([2.0, 1.0, -12.0], np.float32)


def _env_rate(size: int, steps: int, repeats: int) -> float:
    env = gym.make(ENV_ID, image_size=size, max_episode_seconds=600)
    env.reset(seed=0)
    for _ in range(40):  # reach contact first: images and similarity are computed
        env.step(ACTION)
    dt = median_seconds(lambda: [env.step(ACTION) for _ in range(steps)], repeats) / steps
    env.close()
    return 1.0 / dt


def _raw_step_s(size: int, repeats: int) -> float:
    from sonobot.sim.world import CameraConfig, World, WorldConfig

    w = World(WorldConfig(camera=CameraConfig(width=size, height=size)), seed=0)
    q0, _ = w.joint_state()

    def step():
        for _ in range(24):
            q, qd = w.joint_state()
            w.step(w.inverse_dynamics(q, qd, 1600.0 * (q0 - q) - 80.0 * qd))
        w.render()

    t = median_seconds(step, repeats, number=10)
    w.close()
    return t


def _vec_rate(size: int, n_envs: int, steps: int, repeats: int) -> float:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from sonobot.agents.pipelines import single_threaded_workers

    single_threaded_workers()
    venv = make_vec_env(ENV_ID, n_envs=n_envs, seed=0, vec_env_cls=SubprocVecEnv, env_kwargs={"image_size": size, "max_episode_seconds": 600})
    venv.reset()
    acts = np.tile(ACTION, (n_envs, 1))
    for _ in range(40):
        venv.step(acts)
    dt = median_seconds(lambda: [venv.step(acts) for _ in range(steps)], repeats) / steps
    venv.close()
    return n_envs / dt


def add_arguments(parser) -> None:
    add_bench_arguments(parser, default_repeats=5)
    parser.add_argument("--steps", type=int, default=100, help="env steps per timed repeat")


def run(args) -> int:
    repeats, steps = max(3, args.repeats), max(10, args.steps)
    t0 = time.perf_counter()
    rates = {str(s): round(_env_rate(s, steps, repeats), 1) for s in (64, 128, 256)}
    raw = _raw_step_s(128, repeats)
    overhead = (1.0 / rates["128"]) / raw
    vec = round(_vec_rate(128, 2, steps, repeats), 1)
    result = {
        "steps_per_s": rates,
        "steps_per_s_2proc": {"128": vec},
        "scaling_2proc": round(vec / rates["128"], 3),
        "overhead_ratio": round(overhead, 3),
        "raw_step_ms_128": round(raw * 1e3, 3),
        "agent_hz": 10,
        "machine": machine(),
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    for k, v in rates.items():
        print(f"{'1 process, ' + k + ' px':<26}{v:>8.1f} steps/s")
    print(f"{'2 processes, 128 px':<26}{vec:>8.1f} steps/s  (x{result['scaling_2proc']:.2f})")
    print(f"{'overhead ratio':<26}{overhead:>8.3f}  (env step / raw physics + render)")
    write_json(args.json, result)
    return 0
