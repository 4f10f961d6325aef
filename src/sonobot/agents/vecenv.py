"""Vectorized training envs with several envs per worker process (Stable-Baselines3 VecEnv API).

SB3's ``SubprocVecEnv`` runs one env per process and steps them in lock-step: every agent step
the parent sends one action down each pipe and waits for the slowest worker, so a worker that
is descheduled for a moment stalls them all, and each env step pays a pipe round trip.
:class:`GroupedSubprocVecEnv` gives each worker process a group of envs (a ``DummyVecEnv``
inside it, optionally wrapped, e.g. by :class:`sonobot.representation.wrapper.SRStateVecEnv`
so that a worker encodes its group's frames in one batch): one round trip per group, and the
group's steps even out the workers' step times.

:func:`make_vec_env` picks the VecEnv: one process for one env or a group as large as all the
envs, SB3's ``SubprocVecEnv`` for one env per worker, :class:`GroupedSubprocVecEnv` otherwise.
Env k is ``factories[k]()`` wherever it runs, so its seeding does not depend on the grouping.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper, VecEnvIndices

GroupWrapper = Callable[[VecEnv], VecEnv]
"""Applied, in the worker, to the ``DummyVecEnv`` of a group (e.g. batched SR encoding)."""


def make_vec_env(factories: Sequence[Callable[[], gym.Env]], envs_per_worker: int = 1, group_wrapper: GroupWrapper | None = None) -> VecEnv:
    """The VecEnv of ``factories`` (one env each) with ``envs_per_worker`` envs per worker process.

    One env, or ``envs_per_worker >= len(factories)``: a ``DummyVecEnv`` in this process.
    ``envs_per_worker == 1`` without a ``group_wrapper``: SB3's ``SubprocVecEnv``. Otherwise a
    :class:`GroupedSubprocVecEnv` of ``ceil(n / envs_per_worker)`` workers. ``group_wrapper``
    wraps each group's (or the single process's) ``DummyVecEnv``.
    """
    n = len(factories)
    if n < 1:
        raise ValueError("make_vec_env needs at least one env factory")
    if isinstance(envs_per_worker, bool) or not isinstance(envs_per_worker, int) or envs_per_worker < 1:
        raise ValueError(f"envs_per_worker must be an integer >= 1, got {envs_per_worker!r}")
    if n == 1 or envs_per_worker >= n:
        venv = DummyVecEnv(list(factories))
        return group_wrapper(venv) if group_wrapper is not None else venv
    if envs_per_worker == 1 and group_wrapper is None:
        return SubprocVecEnv(list(factories))
    return GroupedSubprocVecEnv(factories, envs_per_worker, group_wrapper)


def _group_worker(remote, parent_remote, payload: CloudpickleWrapper) -> None:
    """One worker: a DummyVecEnv of its group's factories (wrapped), serving the parent's commands."""
    parent_remote.close()
    factories, wrapper = payload.var
    venv = DummyVecEnv(list(factories))
    inner = venv
    if wrapper is not None:
        venv = wrapper(venv)
    while True:
        try:
            cmd, data = remote.recv()
        except (EOFError, KeyboardInterrupt):
            break
        if cmd == "step":
            obs, rewards, dones, infos = venv.step(data)
            remote.send((obs, rewards, dones, list(infos), list(inner.reset_infos)))
        elif cmd == "reset":
            inner._seeds, inner._options = list(data[0]), list(data[1])
            obs = venv.reset()
            remote.send((obs, list(inner.reset_infos)))
        elif cmd == "get_spaces":
            remote.send((venv.observation_space, venv.action_space))
        elif cmd == "get_attr":
            remote.send(venv.get_attr(data[0], data[1]))
        elif cmd == "set_attr":
            remote.send(venv.set_attr(data[0], data[1], data[2]))
        elif cmd == "env_method":
            remote.send(venv.env_method(data[0], *data[1], indices=data[3], **data[2]))
        elif cmd == "is_wrapped":
            remote.send(venv.env_is_wrapped(data[0], data[1]))
        elif cmd == "get_images":
            remote.send(list(venv.get_images()))
        elif cmd == "close":
            venv.close()
            remote.close()
            break
        else:
            raise NotImplementedError(f"`{cmd}` is not implemented in the group worker")


def _concat(parts: list, space: gym.Space):
    """The groups' stacked observations (each (m, ...)) as one (n, ...) batch (Dict spaces per key)."""
    if isinstance(space, gym.spaces.Dict):
        return {key: np.concatenate([p[key] for p in parts]) for key in space.spaces}
    return np.concatenate(parts)


class GroupedSubprocVecEnv(VecEnv):
    """SB3 VecEnv running ``envs_per_worker`` envs in each of its worker processes.

    Env k runs in worker ``k // envs_per_worker`` (the last group may be smaller). Steps,
    resets (with each env's own seed and options), ``get_attr``, ``set_attr``, ``env_method``
    and ``env_is_wrapped`` behave as SB3's ``SubprocVecEnv``'s: ``infos[k]`` carries
    ``terminal_observation`` and ``TimeLimit.truncated`` at an episode's end, and
    ``reset_infos`` the reset's info. ``group_wrapper`` (picklable) wraps each worker's
    ``DummyVecEnv``; the envs' observation space is then the wrapper's.
    """

    def __init__(self, factories: Sequence[Callable[[], gym.Env]], envs_per_worker: int, group_wrapper: GroupWrapper | None = None,
                 start_method: str | None = None) -> None:
        n = len(factories)
        self.bounds = [(s, min(s + envs_per_worker, n)) for s in range(0, n, envs_per_worker)]
        """(first env, one past the last) of each worker's group."""
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(start_method)
        self.remotes, work_remotes = zip(*[ctx.Pipe() for _ in self.bounds])
        self.processes = []
        for work, remote, (lo, hi) in zip(work_remotes, self.remotes, self.bounds):
            process = ctx.Process(target=_group_worker, args=(work, remote, CloudpickleWrapper((list(factories[lo:hi]), group_wrapper))), daemon=True)
            process.start()
            self.processes.append(process)
            work.close()
        self.waiting = self.closed = False
        self.remotes[0].send(("get_spaces", None))
        observation_space, action_space = self.remotes[0].recv()
        super().__init__(n, observation_space, action_space)

    def step_async(self, actions: np.ndarray) -> None:
        for remote, (lo, hi) in zip(self.remotes, self.bounds):
            remote.send(("step", actions[lo:hi]))
        self.waiting = True

    def step_wait(self):
        results = [remote.recv() for remote in self.remotes]
        self.waiting = False
        obs, rewards, dones, infos, reset_infos = zip(*results)
        self.reset_infos = [info for group in reset_infos for info in group]
        return _concat(list(obs), self.observation_space), np.concatenate(rewards), np.concatenate(dones), [i for group in infos for i in group]

    def reset(self):
        for remote, (lo, hi) in zip(self.remotes, self.bounds):
            remote.send(("reset", (self._seeds[lo:hi], self._options[lo:hi])))
        results = [remote.recv() for remote in self.remotes]
        obs, reset_infos = zip(*results)
        self.reset_infos = [info for group in reset_infos for info in group]
        self._reset_seeds()
        self._reset_options()
        return _concat(list(obs), self.observation_space)

    def close(self) -> None:
        if self.closed:
            return
        if self.waiting:
            for remote in self.remotes:
                remote.recv()
        for remote in self.remotes:
            remote.send(("close", None))
        for process in self.processes:
            process.join()
        for remote in self.remotes:
            remote.close()
        self.closed = True

    def _ask(self, cmd: str, indices: VecEnvIndices, make_data: Callable[[list[int]], Any]) -> list:
        """Send `cmd` to the workers holding `indices` (each with its local indices) and return
        the answers per env, in the order of `indices`."""
        wanted = self._get_indices(indices)
        local: dict[int, list[int]] = {}
        for i in wanted:
            w = next(k for k, (lo, hi) in enumerate(self.bounds) if lo <= i < hi)
            local.setdefault(w, []).append(i - self.bounds[w][0])
        for w, idx in local.items():
            self.remotes[w].send((cmd, make_data(idx)))
        answers = {w: self.remotes[w].recv() for w in local}
        out: dict[int, Any] = {}
        for w, idx in local.items():
            for j, value in zip(idx, answers[w] if answers[w] is not None else [None] * len(idx)):
                out[self.bounds[w][0] + j] = value
        return [out[i] for i in wanted]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self._ask("get_attr", indices, lambda idx: (attr_name, idx))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._ask("set_attr", indices, lambda idx: (attr_name, value, idx))

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        return self._ask("env_method", indices, lambda idx: (method_name, method_args, method_kwargs, idx))

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return self._ask("is_wrapped", indices, lambda idx: (wrapper_class, idx))

    def get_images(self) -> Sequence[np.ndarray | None]:
        for remote in self.remotes:
            remote.send(("get_images", None))
        return [image for remote in self.remotes for image in remote.recv()]
