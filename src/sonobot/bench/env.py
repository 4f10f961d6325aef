"""``sonobot bench env``: environment steps per second (F2D, default 10 Hz agent rate).

``steps_per_s``: one process at 64/128/256 px; ``steps_per_s_2proc``: a 2-process
SubprocVecEnv at 128 px (total steps/s); ``overhead_ratio``: env step time divided by the
raw cost of the same step (the physics steps with their torque computation, and one
camera frame), i.e. what the controller chain, US image, similarity and bookkeeping add.

Workload, the same in every measurement: the privileged controller lands the probe on the
target (untimed), then every timed step presses 12 N while sliding along x at 4 mm/s,
reversing every 2 s so the probe sweeps ±4 mm about the target. Every timed step is
thus in contact with a US image and a similarity computed (``coupled_fraction`` reports
it); no timed step runs past the end of an episode (that would raise).

``raw_step_ms_128_in_contact`` is the same raw part measured in the landed state instead
of at home (not part of ``overhead_ratio``): the camera frame and the physics cost more with the
probe pressed on the phantom (more of the arm in view, contact solving), so that ratio
cannot fall to 1 on this workload even without any overhead. ``ratios`` therefore gives the
env step over this in-contact floor (:func:`ratios`), and the US image over the camera frame.

``profile_cpu_ms_128`` splits one 128 px step (CPU ms): render, physics (joint reads, inverse
dynamics, world steps: what the raw part times), sensor_reads (F/T and probe pose per
substep), control_chain (admittance, IK/Jacobian, safety, PD law, the rest of the arm's
loop), us_image, similarity (the referee's MI against the true-pose template), yaw_bank (the
test-time similarity over the template bank and the image's offset along the array,
:class:`sonobot.ultrasound.TemplateBank`), contact_and_pose (contact rays, probe pose in the phantom),
rest (observation, reward, info, bookkeeping).

``cpu_ms_per_step`` gives the CPU time behind the figures (all threads of a process,
from the kernel's accounting), and ``overhead_ratio_cpu`` the same ratio in CPU time: on
cores shared with other jobs they stay meaningful where wall-clock rates do not. For the 2-process run it is given per worker and for the parent
(which only sends actions and receives observations): when a worker needs as much CPU
per step as the single process, the workers do not slow each other down, and a scaling
below 2 means the cores were not free.
"""

from __future__ import annotations

import os
import statistics
import time

import gymnasium as gym
import numpy as np

from sonobot.utils.timing import add_bench_arguments, machine, write_json

ENV_ID = "sonobot/UltrasoundScan-v0"
PRESS_N = 12.0
"""Normal force (N) commanded in the timed steps."""
SLIDE_N = 2.0
"""Lateral force command (N) of the timed steps: 4 mm/s with the lateral damping of 500 N·s/m."""
LAND_STEPS = 150
"""Most untimed steps the privileged controller gets to reach a coupled image."""


def slide_action(k: int) -> np.ndarray:
    """Action (N, world frame) of timed step `k`: press and slide along ±x, the direction
    reversing every 20 steps (2 s) after the first 10, so the probe sweeps about where it landed."""
    sign = 1.0 if ((k + 10) // 20) % 2 == 0 else -1.0
    return np.array([SLIDE_N * sign, 0.0, -PRESS_N], np.float32)


def _env_kwargs(size: int, renderer: str = "tiny") -> dict:
    return {"image_size": size, "max_episode_seconds": 600, "renderer": renderer}


def _land(step, infos: list[dict]) -> list[dict]:
    """Untimed warm-up: the privileged controller drives every env until all show a coupled image."""
    from sonobot.baselines.scripted import PrivilegedController

    ctrl = PrivilegedController()
    for _ in range(LAND_STEPS):
        if all(i["us_coupled"] for i in infos):
            return infos
        infos = step(np.stack([ctrl.act(i) for i in infos]))
    raise RuntimeError(f"the privileged controller did not reach a coupled US image within {LAND_STEPS} steps")


class _Workload:
    """The timed steps: counts coupled steps and refuses a step that ends an episode."""

    def __init__(self, step) -> None:
        self.step, self.k, self.coupled, self.total = step, 0, 0, 0

    def run(self, steps: int) -> None:
        for _ in range(steps):
            infos = self.step(slide_action(self.k)[None, :])
            self.k += 1
            self.total += len(infos)
            self.coupled += sum(bool(i["us_coupled"]) for i in infos)

    @property
    def coupled_fraction(self) -> float:
        return self.coupled / max(self.total, 1)


def _timed(run, steps: int, repeats: int, cpu_seconds=time.process_time) -> tuple[float, float]:
    """Median wall and CPU seconds per step of `run(steps)` over `repeats` (one untimed warm-up run)."""
    run(steps)
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), cpu_seconds()
        run(steps)
        wall.append((time.perf_counter() - t0) / steps)
        cpu.append((cpu_seconds() - c0) / steps)
    return statistics.median(wall), statistics.median(cpu)


def _single_env(size: int, steps: int, repeats: int, renderer: str = "tiny") -> dict:
    env = gym.make(ENV_ID, **_env_kwargs(size, renderer))
    _, info = env.reset(seed=0)

    def step(actions: np.ndarray) -> list[dict]:
        _, _, terminated, truncated, info = env.step(actions[0])
        if terminated or truncated:
            raise RuntimeError("the benchmark workload ended an episode; its timings would include a reset")
        return [info]

    _land(step, [info])
    world = env.unwrapped.world
    landed = world.save_state()
    raw_here, raw_here_cpu = _raw_step_s(world, repeats)
    world.restore_state(landed)
    work = _Workload(step)
    wall, cpu = _timed(work.run, steps, repeats)
    profile = _profile(env.unwrapped, work, steps)
    env.close()
    return {"steps_per_s": 1.0 / wall, "cpu_ms": cpu * 1e3, "coupled_fraction": work.coupled_fraction, "raw_in_contact_s": raw_here,
            "raw_in_contact_cpu_s": raw_here_cpu, "profile_ms": profile}


PROFILE_PARTS = {
    "physics": ("world", ("joint_lists", "inverse_dynamics_list", "step")),
    "sensor_reads": ("world", ("sense_force", "sense_force_lists")),
    "control_chain": ("arm", ("apply",)),
    "render": ("world", ("render",)),
    "measure": ("env", ("_measure",)),
    "us_image": ("sim", ("image",)),
    "similarity": ("matcher", ("similarity", "bin_weights")),
    "yaw_bank": ("bank", ("match",)),
}
"""Profile entries: the objects and methods whose CPU time each one sums (``control_chain``
is then reduced by the physics and sensor reads inside it, ``measure`` is reported less the
US image, similarity and yaw bank, as ``contact_and_pose``; ``similarity`` includes the
smoothing and binning of the image that the env does once for the referee's template and the bank)."""


def _profile(env, work: _Workload, steps: int) -> dict:
    """CPU ms per agent step of the parts of an env step, from timers wrapped around the
    methods of PROFILE_PARTS during `steps` more steps of the workload (the timers add a few
    microseconds per wrapped call, ~0.1 ms per step)."""
    targets = {"world": env.world, "arm": env.arm, "env": env, "sim": env._us_sim(), "matcher": env._matcher(), "bank": env._bank()}
    totals = dict.fromkeys(PROFILE_PARTS, 0.0)
    clock = time.process_time

    def timed(part: str, fn):
        def wrapper(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                totals[part] += clock() - t0
        return wrapper

    wrapped = []
    for part, (owner, names) in PROFILE_PARTS.items():
        obj = targets[owner]
        for name in names:
            setattr(obj, name, timed(part, getattr(obj, name)))
            wrapped.append((obj, name))
    try:
        t0 = clock()
        work.run(steps)
        total = clock() - t0
    finally:
        for obj, name in wrapped:
            delattr(obj, name)  # the instance attribute shadowed the class's method
    ms = {k: v / steps * 1e3 for k, v in totals.items()}
    out = {"env_step": total / steps * 1e3, "render": ms["render"], "physics": ms["physics"], "sensor_reads": ms["sensor_reads"],
           "control_chain": ms["control_chain"] - ms["physics"] - ms["sensor_reads"], "us_image": ms["us_image"],
           "similarity": ms["similarity"], "yaw_bank": ms["yaw_bank"],
           "contact_and_pose": ms["measure"] - ms["us_image"] - ms["similarity"] - ms["yaw_bank"]}
    out["rest"] = out["env_step"] - ms["control_chain"] - ms["measure"] - ms["render"]
    return {k: round(v, 3) for k, v in out.items()}


def _raw_step_s(world, repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of the raw part of one agent step in `world`: 24 physics
    steps with computed-torque PD torques holding the arm where it is, and one camera frame."""
    q0, _ = world.joint_state()

    def steps(n: int) -> None:
        for _ in range(n):
            for _ in range(24):
                q, qd = world.joint_state()
                world.step(world.inverse_dynamics(q, qd, 1600.0 * (q0 - q) - 80.0 * qd))
            world.render()

    return _timed(steps, 10, repeats)


def _raw_home_s(size: int, repeats: int, renderer: str = "tiny") -> tuple[float, float]:
    """The raw part of ``overhead_ratio``: :func:`_raw_step_s` in a fresh world, the arm at home (free air)."""
    from sonobot.sim.world import CameraConfig, World, WorldConfig

    with World(WorldConfig(camera=CameraConfig(width=size, height=size, renderer=renderer)), seed=0) as w:
        return _raw_step_s(w, repeats)


def _process_cpu_s(pid: int) -> float | None:
    """CPU seconds (user + system, all threads) a process has used so far; None off Linux."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _vec_env(size: int, n_envs: int, steps: int, repeats: int, renderer: str = "tiny") -> dict:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from sonobot.agents.pipelines import single_threaded_workers

    single_threaded_workers()
    venv = make_vec_env(ENV_ID, n_envs=n_envs, seed=0, vec_env_cls=SubprocVecEnv, env_kwargs=_env_kwargs(size, renderer))
    venv.reset()
    infos = list(venv.reset_infos)

    def step(actions: np.ndarray) -> list[dict]:
        _, _, dones, infos = venv.step(np.broadcast_to(actions, (n_envs, 3)) if len(actions) == 1 else actions)
        if dones.any():
            raise RuntimeError("the benchmark workload ended an episode; its timings would include a reset")
        return list(infos)

    _land(step, infos)
    work = _Workload(step)
    pids = [p.pid for p in venv.processes]
    c0 = [_process_cpu_s(pid) for pid in pids]
    wall, parent_cpu = _timed(work.run, steps, repeats)
    c1 = [_process_cpu_s(pid) for pid in pids]
    venv.close()
    timed_steps = steps * (repeats + 1)  # the workers' counters also cover the warm-up run
    workers = [round((b - a) / timed_steps * 1e3, 3) if a is not None and b is not None else None for a, b in zip(c0, c1)]
    return {"steps_per_s": n_envs / wall, "parent_cpu_ms": parent_cpu * 1e3, "worker_cpu_ms": workers,
            "coupled_fraction": work.coupled_fraction}


def ratios(single: dict) -> dict:
    """The figures of issue 44 as ratios to floors measured in the same run, from one
    :func:`_single_env` result: ``env_over_raw_in_contact`` (wall) and ``..._cpu`` (CPU time),
    the env step over the raw part (physics + one camera frame) measured in the same landed
    state (goal <= 1.25); ``us_over_frame``, the US image with the similarities (the referee's
    template and the yaw bank with its lateral reading) over the step's camera frame, CPU time
    from the profile (goal <= 0.5)."""
    prof = single["profile_ms"]
    return {"env_over_raw_in_contact": round(1.0 / single["steps_per_s"] / single["raw_in_contact_s"], 3),
            "env_over_raw_in_contact_cpu": round(single["cpu_ms"] / (single["raw_in_contact_cpu_s"] * 1e3), 3),
            "us_over_frame": round((prof["us_image"] + prof["similarity"] + prof["yaw_bank"]) / prof["render"], 3)}


def add_arguments(parser) -> None:
    add_bench_arguments(parser, default_repeats=5)
    parser.add_argument("--steps", type=int, default=100, help="env steps per timed repeat")
    from sonobot.sim.camera import RENDERERS

    parser.add_argument("--renderer", choices=tuple(RENDERERS), default="tiny",
                        help="camera renderer: tiny (PyBullet's CPU renderer, the default) or egl (OpenGL through PyBullet's EGL plugin: "
                             "a GPU where its driver offers EGL, else software OpenGL)")


def run(args) -> int:
    repeats, steps = max(3, args.repeats), max(10, args.steps)
    t0 = time.perf_counter()
    single = {str(s): _single_env(s, steps, repeats, args.renderer) for s in (64, 128, 256)}
    rates = {k: round(v["steps_per_s"], 1) for k, v in single.items()}
    raw, raw_cpu = _raw_home_s(128, repeats, args.renderer)
    overhead = (1.0 / single["128"]["steps_per_s"]) / raw
    vec = _vec_env(128, 2, steps, repeats, args.renderer)
    vec_rate = round(vec["steps_per_s"], 1)
    result = {
        "steps_per_s": rates,
        "steps_per_s_2proc": {"128": vec_rate},
        "scaling_2proc": round(vec_rate / rates["128"], 3),
        "overhead_ratio": round(overhead, 3),
        "raw_step_ms_128": round(raw * 1e3, 3),
        "overhead_ratio_cpu": round(single["128"]["cpu_ms"] / (raw_cpu * 1e3), 3),
        "raw_step_cpu_ms_128": round(raw_cpu * 1e3, 3),
        "raw_step_ms_128_in_contact": round(single["128"]["raw_in_contact_s"] * 1e3, 3),
        "raw_step_cpu_ms_128_in_contact": round(single["128"]["raw_in_contact_cpu_s"] * 1e3, 3),
        "ratios": ratios(single["128"]),
        "profile_cpu_ms_128": single["128"]["profile_ms"],
        "cpu_ms_per_step": {
            "1proc": {k: round(v["cpu_ms"], 3) for k, v in single.items()},
            "2proc_128_workers": vec["worker_cpu_ms"],
            "2proc_128_parent": round(vec["parent_cpu_ms"], 3),
        },
        "coupled_fraction": min([v["coupled_fraction"] for v in single.values()] + [vec["coupled_fraction"]]),
        "agent_hz": 10,
        "renderer": args.renderer,
        "machine": machine(),
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    for k, v in rates.items():
        print(f"{'1 process, ' + k + ' px':<26}{v:>8.1f} steps/s  ({single[k]['cpu_ms']:.2f} ms CPU per step)")
    workers = ", ".join("?" if w is None else f"{w:.2f}" for w in vec["worker_cpu_ms"])
    print(f"{'2 processes, 128 px':<26}{vec_rate:>8.1f} steps/s  (x{result['scaling_2proc']:.2f}; CPU per step: "
          f"workers {workers} ms, parent {vec['parent_cpu_ms']:.2f} ms)")
    print(f"{'overhead ratio':<26}{overhead:>8.3f}  (env step / raw physics + render; in CPU time {result['overhead_ratio_cpu']:.3f})")
    r = result["ratios"]
    print(f"{'env / raw in contact':<26}{r['env_over_raw_in_contact']:>8.3f}  (in CPU time {r['env_over_raw_in_contact_cpu']:.3f}; goal <= 1.25)")
    print(f"{'US image + MI / frame':<26}{r['us_over_frame']:>8.3f}  (CPU time; goal <= 0.5)")
    print(f"{'coupled steps':<26}{100 * result['coupled_fraction']:>7.1f}%")
    print("CPU ms per 128 px step: " + ", ".join(f"{k} {v:.2f}" for k, v in result["profile_cpu_ms_128"].items()))
    write_json(args.json, result)
    return 0
