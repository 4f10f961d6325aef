"""Experiments past one process: episodes and runs spread as Ray tasks (``pip install sonobot[ray]``).

Two entry points, both returning exactly what the serial loop returns, in the same order:

* :func:`map_episodes` runs seeded evaluation episodes on Ray actors. Each actor builds its
  own env and policy once (``make() -> (env, act)``, a picklable recipe: the env itself cannot
  travel) and runs the seeds it is handed on that env. An episode depends only on its reset
  seed (``env.reset(seed=s)`` re-seeds the env; the finishers start anew when simulated time
  goes back), so which actor runs it, and after which episode, changes nothing: the results
  equal the serial ones byte for byte (``tests/ray/test_distributed.py`` checks it).
* :func:`fan_out` computes ``[fn(x) for x in items]`` with one Ray task per item: whole Table I
  cells, whole training runs of Table II, each of which owns its envs and generators.

Both run serially in this process, without importing Ray, unless :class:`Spread` asks for
workers (``--workers N``) or a cluster (``--ray-address``). With an address the driver joins
that cluster (``ray start --head`` on one node, ``ray start --address HEAD:6379`` on the
others); without one it starts a local Ray with ``num_cpus=workers`` and stops it afterwards.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence

WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Environment of every Ray worker: one BLAS/OpenMP thread, as the SubprocVecEnv workers
(:func:`sonobot.agents.pipelines.single_threaded_workers`): K workers on K cores."""

RAY_MISSING = "needs Ray, an optional extra: pip install 'sonobot[ray]'"


@dataclass(frozen=True)
class Spread:
    """Where a command's episodes or runs go."""

    workers: int = 1
    """Ray workers (actors or concurrent tasks), one CPU each; 1 without an address: serial,
    in this process, without Ray."""
    address: str | None = None
    """Address of a running Ray cluster to join (``HOST:6379`` or ``auto``; see
    docs/distributed.md); None: a local Ray of `workers` CPUs, started and stopped here."""

    def __post_init__(self) -> None:
        if not isinstance(self.workers, int) or isinstance(self.workers, bool) or self.workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {self.workers!r}")
        if self.address is not None and (not isinstance(self.address, str) or not self.address.strip()):
            raise ValueError(f"ray address must be a non-empty string such as HOST:6379 or 'auto', got {self.address!r}")

    @property
    def serial(self) -> bool:
        """Whether everything runs in this process (one worker, no cluster)."""
        return self.workers == 1 and self.address is None


def add_spread_arguments(parser) -> None:
    """``--workers N`` and ``--ray-address ADDR`` (the fields of :class:`Spread`)."""
    parser.add_argument("--workers", type=int, default=1,
                        help="spread the work over N Ray workers (one CPU each; default 1: serial, without Ray)")
    parser.add_argument("--ray-address", default=None, metavar="ADDR",
                        help="join the Ray cluster at ADDR (HOST:6379, or 'auto' on a node of it) instead of a local Ray "
                             "(docs/distributed.md)")


def spread_from_args(args) -> Spread:
    """The :class:`Spread` of the options of :func:`add_spread_arguments`."""
    return Spread(workers=args.workers, address=args.ray_address)


def import_ray():
    """The ``ray`` module; ValueError saying how to install it if it is missing."""
    try:
        import ray
    except ModuleNotFoundError as exc:
        if exc.name != "ray":
            raise
        raise ValueError(f"--workers > 1 or --ray-address {RAY_MISSING}") from None
    return ray


@contextlib.contextmanager
def ray_session(spread: Spread) -> Iterator[Any]:
    """Ray, connected for the block: the cluster at ``spread.address``, or a local Ray of
    ``spread.workers`` CPUs without its dashboard; what this block started it stops again (a
    Ray already connected in this process is used and left as it is)."""
    ray = import_ray()
    if ray.is_initialized():
        yield ray
        return
    path = {"PYTHONPATH": os.environ["PYTHONPATH"]} if os.environ.get("PYTHONPATH") else {}  # a source checkout's
    runtime_env = {"env_vars": dict(WORKER_ENV, **path)}
    if spread.address is not None:
        ray.init(address=spread.address, runtime_env=runtime_env, log_to_driver=False)
    else:
        ray.init(num_cpus=spread.workers, include_dashboard=False, runtime_env=runtime_env, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()


def worker_count(ray, spread: Spread) -> int:
    """How many workers to start: ``spread.workers`` if it asks for more than one, else (one
    worker on a cluster) one per CPU of the cluster."""
    return spread.workers if spread.workers > 1 else max(1, int(ray.cluster_resources().get("CPU", 1)))


def fan_out(fn: Callable[[Any], Any], items: Iterable, spread: Spread, cpus: float = 1) -> list:
    """``[fn(x) for x in items]``, each call a Ray task of `cpus` CPUs unless `spread` is serial
    (`fn` and the items must pickle; a task's exception is raised here)."""
    items = list(items)
    if spread.serial or len(items) < 2:
        return [fn(x) for x in items]
    with ray_session(spread) as ray:
        task = ray.remote(num_cpus=cpus, max_retries=0)(_call)
        return ray.get([task.remote(fn, x) for x in items])


def _call(fn, x):
    return fn(x)


class _EpisodeActor:
    """One env and policy (from ``make()``) that runs the episodes it is handed."""

    def __init__(self, make: Callable[[], tuple]) -> None:
        import torch

        torch.set_num_threads(1)
        self.env, self.act = make()

    def run(self, seed: int):
        from sonobot.evaluation import run_episode

        return run_episode(self.env, self.act, seed)


def map_episodes(make: Callable[[], tuple], seeds: Sequence[int], spread: Spread, progress: bool = False,
                 desc: str = "episodes") -> list:
    """``[run_episode(env, act, s) for s in seeds]`` (:func:`sonobot.evaluation.run_episode`) with
    ``env, act = make()``; the episodes spread over ``spread``'s Ray actors (each builds its own
    env and policy once and takes the next seed when it is free) unless it is serial.

    `make` must pickle (a module-level function or a :func:`functools.partial` of one)."""
    from tqdm import tqdm

    from sonobot.evaluation import run_episode

    seeds = [int(s) for s in seeds]
    if spread.serial:
        env, act = make()
        try:
            return [run_episode(env, act, s) for s in tqdm(seeds, desc=desc, disable=not progress, leave=False)]
        finally:
            env.close()
    with ray_session(spread) as ray:
        from ray.util import ActorPool

        actor = ray.remote(num_cpus=1, max_restarts=0)(_EpisodeActor)
        actors = [actor.remote(make) for _ in range(min(worker_count(ray, spread), len(seeds)))]
        try:
            pool = ActorPool(actors)
            runs = pool.map(lambda a, s: a.run.remote(s), seeds)  # in the order of the seeds
            return list(tqdm(runs, total=len(seeds), desc=desc, disable=not progress, leave=False))
        finally:
            for a in actors:  # ends the actor's process, and with it its env
                ray.kill(a)


def episode_runner(make: Callable[[], tuple], spread: Spread) -> Callable[[list, bool, str], list]:
    """``runner(seeds, progress, desc)`` for :func:`sonobot.evaluation.evaluate`: :func:`map_episodes`
    of `make` on `spread`."""

    def runner(seeds: list, progress: bool, desc: str) -> list:
        return map_episodes(make, seeds, spread, progress, desc)

    return runner
