"""``sonobot collect``: roll out behaviour policies and store SR training data.

The collection is split into chunks of a few episodes. Episode e is reset and driven from
seeds derived from (seed, e) only, so a chunk is the same whoever collects it and whenever:
workers take chunks in any order, and a rerun of an interrupted collection skips the chunks
already on disk (recorded in the manifest, or found whole on disk) and collects the rest —
the final dataset equals an uninterrupted one. The format is in
:mod:`sonobot.representation.dataset`, the policy mix in
:mod:`sonobot.representation.policies`.

Example (20 episodes, 2 processes)::

    sonobot collect --episodes 20 --out data/sr_small --workers 2
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from sonobot.representation.config import CollectConfig, config_from_dict, config_to_dict
from sonobot.representation.dataset import (
    DATASET_FORMAT,
    DATASET_VERSION,
    MANIFEST,
    EpisodeRecorder,
    chunk_name,
    concat_parts,
    read_chunk,
    read_manifest,
    write_chunk,
    write_manifest,
)
from sonobot.representation.policies import POLICIES, check_mix, draw_kind, parse_mix
from sonobot.sim.phantoms import yaw_symmetry
from sonobot.sim.randomisation import add_randomise_argument, randomisation_from_assignments

EnvFactory = Callable[[CollectConfig], gym.Env]
"""Builds the environment a worker collects from."""

RESUMABLE_FIELDS = ("episodes",)
"""CollectConfig fields a resumed collection may change (more episodes extend it)."""


def make_env(cfg: CollectConfig) -> gym.Env:
    """The registered sonobot environment ``cfg.env_id`` with ``cfg.env_options``."""
    import sonobot.env  # noqa: F401  (registers the ids)

    return gym.make(cfg.env_id, **cfg.env_options)


def episode_rngs(cfg: CollectConfig, episode: int) -> tuple[int, np.random.Generator]:
    """(env reset seed, policy generator) of episode `episode`: functions of (seed, episode)."""
    env_ss, policy_ss = np.random.SeedSequence([cfg.seed, int(episode)]).spawn(2)
    return int(env_ss.generate_state(1)[0]), np.random.default_rng(policy_ss)


def run_episode(env: gym.Env, cfg: CollectConfig, episode: int) -> dict[str, np.ndarray]:
    """Roll out episode `episode` (policy kind drawn from the mix) and return its arrays."""
    env_seed, rng = episode_rngs(cfg, episode)
    kind = draw_kind(cfg.policy_mix, rng)
    obs, info = env.reset(seed=env_seed)
    policy = POLICIES[kind](env, rng, cfg)
    world = getattr(env.unwrapped, "world", None)
    recorder = EpisodeRecorder(episode, kind, yaw_symmetry(world.phantom) if world is not None else None)
    recorder.start(obs, info)
    done = False
    while not done:
        action = policy.act(obs, info)
        obs, reward, terminated, truncated, info = env.step(action)
        recorder.step(action, reward, terminated, obs, info)
        done = terminated or truncated
    return recorder.arrays()


def collect_chunk(cfg: CollectConfig, chunk: int, out: str | Path, env_factory: EnvFactory = make_env) -> dict[str, Any]:
    """Collect chunk `chunk`, write its file atomically, return its manifest entry."""
    t0 = time.perf_counter()
    env = env_factory(cfg)
    try:
        parts = [run_episode(env, cfg, e) for e in cfg.chunk_episodes(chunk)]
    finally:
        env.close()
    arrays = concat_parts(parts)
    path = Path(out) / chunk_name(chunk)
    write_chunk(path, arrays)
    return _entry(chunk, path, arrays, time.perf_counter() - t0)


def _entry(chunk: int, path: Path, arrays: dict[str, np.ndarray], seconds: float | None) -> dict[str, Any]:
    ids = arrays["episode_id"]
    kinds, counts = np.unique(arrays["episode_policy"], return_counts=True)
    return {
        "chunk": chunk,
        "file": path.name,
        "bytes": path.stat().st_size,
        "episodes": [int(ids.min()), int(ids.max()) + 1],
        "frames": int(len(arrays["frames"])),
        "image_shape": list(arrays["frames"].shape[1:]),
        "transitions": int(len(arrays["reward"])),
        "policies": {str(k): int(c) for k, c in zip(kinds, counts)},
        "seconds": None if seconds is None else round(seconds, 3),
    }


def _job(args: tuple[CollectConfig, int, str, EnvFactory]) -> dict[str, Any]:
    return collect_chunk(*args)


def _check_resume(manifest: dict[str, Any], cfg: CollectConfig, out: Path) -> None:
    old = config_from_dict(CollectConfig, manifest["collect_config"], source=str(out / MANIFEST))
    differ = [f for f in config_to_dict(cfg) if f not in RESUMABLE_FIELDS and getattr(old, f) != getattr(cfg, f)]
    if differ:
        detail = ", ".join(f"{f}: {getattr(old, f)!r} there, {getattr(cfg, f)!r} now" for f in differ)
        raise ValueError(f"{out} holds a collection with other settings ({detail}); resume with the same settings or use another --out folder")


def finished_chunks(cfg: CollectConfig, out: Path, manifest: dict[str, Any] | None) -> dict[int, dict[str, Any]]:
    """Chunks of the plan already on disk: in the manifest with an intact file of the
    recorded size, or written whole but not yet recorded (the run stopped in between)."""
    done: dict[int, dict[str, Any]] = {}
    recorded = {int(k): v for k, v in (manifest or {}).get("chunks", {}).items()}
    for chunk in range(cfg.n_chunks):
        episodes = cfg.chunk_episodes(chunk)
        want = [episodes.start, episodes.stop]
        path = out / chunk_name(chunk)
        entry = recorded.get(chunk)
        if entry is not None and entry.get("episodes") == want and path.is_file() and path.stat().st_size == entry.get("bytes"):
            done[chunk] = entry
        elif path.is_file():
            try:
                arrays = read_chunk(path)
            except ValueError:
                continue  # damaged: collect again
            if arrays["episode_id"].tolist() == list(episodes):
                done[chunk] = _entry(chunk, path, arrays, None)
    return done


def collect(cfg: CollectConfig, out: str | Path, workers: int = 1, env_factory: EnvFactory = make_env, progress: bool = True) -> dict[str, Any]:
    """Collect (or resume collecting) ``cfg`` into folder `out`; returns the final manifest.

    workers > 1 collects chunks in that many spawned processes (`env_factory` must then be
    picklable: a module-level function or class). Every finished chunk is in
    the manifest before the next one is waited for, so an interruption at any point loses
    at most the chunks in progress.
    """
    check_mix(cfg.policy_mix)
    if not (isinstance(workers, int) and 1 <= workers <= 256):
        raise ValueError(f"workers must be an integer in [1, 256], got {workers!r}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    for stale in out.glob(".*.tmp-*"):  # left by a run killed mid-write; never a finished file
        stale.unlink()
    manifest = None
    if (out / MANIFEST).exists():
        manifest = read_manifest(out)
        _check_resume(manifest, cfg, out)
    done = finished_chunks(cfg, out, manifest)
    manifest = {"format": DATASET_FORMAT, "version": DATASET_VERSION, "collect_config": config_to_dict(cfg), "chunks": {}, "complete": False}

    def record(entry: dict[str, Any] | None = None) -> None:
        if entry is not None:
            done[entry["chunk"]] = entry
        manifest["chunks"] = {str(k): done[k] for k in sorted(done)}
        manifest["complete"] = len(done) == cfg.n_chunks
        write_manifest(out, manifest)

    record()
    todo = [c for c in range(cfg.n_chunks) if c not in done]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.episodes, initial=sum(len(cfg.chunk_episodes(c)) for c in done), desc="collect", unit="ep", dynamic_ncols=True)
    jobs = [(cfg, c, str(out), env_factory) for c in todo]
    try:
        if workers == 1 or len(jobs) <= 1:
            results = map(_job, jobs)
            pool = None
        else:
            pool = mp.get_context("spawn").Pool(min(workers, len(jobs)))
            results = pool.imap_unordered(_job, jobs)
        try:
            for entry in results:
                record(entry)
                if bar is not None:
                    bar.update(entry["episodes"][1] - entry["episodes"][0])
                    bar.set_postfix(frames=sum(e["frames"] for e in done.values()))
        finally:
            if pool is not None:
                pool.terminate()
                pool.join()
    finally:
        if bar is not None:
            bar.close()
    return manifest


def collection_summary(manifest: dict[str, Any]) -> dict[str, Any]:
    """Totals of a manifest: episodes, frames, transitions, policy counts, ms per frame."""
    chunks = list(manifest["chunks"].values())
    timed = [c for c in chunks if c.get("seconds")]
    policies: dict[str, int] = {}
    for c in chunks:
        for k, n in c["policies"].items():
            policies[k] = policies.get(k, 0) + n
    frames_timed = sum(c["frames"] for c in timed)
    return {
        "episodes": sum(c["episodes"][1] - c["episodes"][0] for c in chunks),
        "frames": sum(c["frames"] for c in chunks),
        "transitions": sum(c["transitions"] for c in chunks),
        "policies": policies,
        "ms_per_frame_per_worker": round(1000 * sum(c["seconds"] for c in timed) / frames_timed, 3) if frames_timed else None,
        "complete": manifest["complete"],
    }


def _mix_arg(text: str) -> dict[str, float]:
    try:
        return parse_mix(text)
    except ValueError as exc:  # argparse shows only ArgumentTypeError messages
        raise argparse.ArgumentTypeError(str(exc)) from exc


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = CollectConfig()
    parser.add_argument("--episodes", type=int, default=d.episodes, help=f"episodes to collect (default {d.episodes})")
    parser.add_argument("--out", required=True, help="dataset folder (created; an unfinished one is resumed)")
    parser.add_argument("--env-id", default=d.env_id, help=f"Gymnasium id (default {d.env_id})")
    parser.add_argument("--phantom", default=None, help="env option phantom (default: the env's)")
    parser.add_argument("--motion", default=None, help="env option motion (default: the env's)")
    parser.add_argument("--image-size", type=int, default=None, help="env option image_size, pixels (default: the env's)")
    parser.add_argument("--max-episode-seconds", type=float, default=None, help="env option max_episode_seconds (default: the env's)")
    add_randomise_argument(parser)
    mix = ",".join(f"{k}={v:g}" for k, v in d.policy_mix.items())
    parser.add_argument("--mix", type=_mix_arg, default=None, help=f"policy mix KIND=WEIGHT,... (default {mix}; kinds: {', '.join(sorted(POLICIES))})")
    parser.add_argument("--noise-std", type=float, nargs=2, metavar=("LO", "HI"), default=d.noise_std, help=f"range (N) of the privileged controller's command noise std (default {d.noise_std[0]} {d.noise_std[1]})")
    parser.add_argument("--chunk-episodes", type=int, default=d.episodes_per_chunk, help=f"episodes per chunk file (default {d.episodes_per_chunk})")
    parser.add_argument("--seed", type=int, default=d.seed, help=f"master seed (default {d.seed})")
    parser.add_argument("--workers", type=int, default=1, help="collection processes (default 1)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def config_from_args(args: argparse.Namespace) -> CollectConfig:
    """The CollectConfig the command line asks for."""
    env_options = {k: v for k, v in (("phantom", args.phantom), ("motion", args.motion), ("image_size", args.image_size), ("max_episode_seconds", args.max_episode_seconds)) if v is not None}
    if args.randomise:
        env_options["randomisation"] = randomisation_from_assignments(args.randomise)
    cfg = CollectConfig(episodes=args.episodes, episodes_per_chunk=args.chunk_episodes, env_id=args.env_id, env_options=env_options, noise_std=tuple(args.noise_std), seed=args.seed)
    return cfg if args.mix is None else replace(cfg, policy_mix=args.mix)


def run(args: argparse.Namespace) -> int:
    cfg = config_from_args(args)
    t0 = time.perf_counter()
    manifest = collect(cfg, args.out, workers=args.workers, progress=not args.no_progress)
    summary = collection_summary(manifest)
    wall = time.perf_counter() - t0
    print(f"{args.out}: {summary['episodes']} episodes, {summary['frames']} frames, policies {summary['policies']}; "
          f"this run {wall:.1f} s wall, {summary['ms_per_frame_per_worker']} ms/frame per worker")
    return 0
