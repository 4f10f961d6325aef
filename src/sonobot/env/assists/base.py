"""What every assist shares: an ActionWrapper on an F2D env stack that reads the sensor part of
the last step's info, and the checks of its settings.

An assist wraps the env stack a policy acts on (e.g. ``policy.make_env()``: actions in the
stack's [-1, 1] scaling) or the raw env (newtons). It keeps the info of the last ``reset`` or
``step`` (what the policy saw when it chose its action), changes the action on its way in from
that info's top level alone (:data:`sonobot.env.scan_env.SENSOR_INFO`; never
``info["privileged"]``), and clears its episode's memory in :meth:`Assist.reset`.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np


def check_number(owner: str, name: str, value, lo: float, hi: float, open_low: bool = False, open_high: bool = False) -> None:
    """ValueError naming ``owner.name`` unless `value` is a finite number (not a bool) in the
    range from `lo` to `hi` (each end open if asked): the settings checks of the assists' configs."""
    ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    ok = ok and (value > lo if open_low else value >= lo) and (value < hi if open_high else value <= hi)
    if not ok:
        left, right = "(" if open_low else "[", ")" if open_high else "]"
        raise ValueError(f"{owner}.{name} must be a number in {left}{lo:g}, {hi:g}{right}, got {value!r}")


def check_info(info, keys, what: str) -> None:
    """ValueError unless `info` is a dict holding every one of `keys` at its top level: `what`
    (the caller, for the message) acts on the env's info of the last step."""
    if not isinstance(info, dict) or any(k not in info for k in keys):
        raise ValueError(f"{what} acts on the env's info: {list(keys)} in the info of the last step")


class StillGate:
    """Whether the probe has been still: its net lateral displacement over the last `window_s`
    seconds below `speed_mm_s` times the time (from ``info["probe_position"]``, the forward
    kinematics, and ``info["time_s"]``). It keeps the track of one episode (or one contact):
    make a new one to start another."""

    def __init__(self, speed_mm_s: float, window_s: float) -> None:
        self.speed_mm_s, self.window_s = float(speed_mm_s), float(window_s)
        self._track: deque[tuple[float, np.ndarray]] = deque()

    def __call__(self, info: dict, what: str = "a gate on stillness") -> bool:
        """Record the probe's place at this step; whether it has been still over the window
        (never before the track is `window_s` old). `what` names the caller in the error."""
        check_info(info, ("probe_position", "time_s"), what)
        t, xy = float(info["time_s"]), np.asarray(info["probe_position"], dtype=float)[:2]
        track = self._track
        track.append((t, xy))
        while len(track) > 1 and track[1][0] <= t - self.window_s + 1e-9:
            track.popleft()
        t0, xy0 = track[0]
        return t - t0 >= self.window_s - 1e-9 and 1e3 * float(np.linalg.norm(xy - xy0)) < self.speed_mm_s * (t - t0)


class Assist(gym.ActionWrapper):
    """An assist (see the module): subclasses set `name`, `config_class` and `info_keys`, and
    implement :meth:`_finish` (and :meth:`restart` if they keep an episode's memory).

    ``self.bound`` is the wrapped action space's bound, ``self.force_scale`` the newtons per
    action unit (the raw env's bound over the wrapped one's: 15 on a policy's [-1, 1] stack,
    1 on the raw env) and ``self.agent_hz`` the env's agent rate."""

    name = "assist"
    """Its key in the registry (:data:`sonobot.env.assists.ASSISTS`) and in results files."""
    config_class: type = object
    """Its settings dataclass."""
    info_keys: tuple[str, ...] = ()
    """The top-level info keys it reads every step."""

    def __init__(self, env: gym.Env, config=None) -> None:
        super().__init__(env)
        config = self.config_class() if config is None else config
        if not isinstance(config, self.config_class):
            raise ValueError(f"the assist {self.name} takes a {self.config_class.__name__}, got {type(config).__name__}")
        self.config = config
        base = env.unwrapped
        cfg = getattr(base, "cfg", None)
        if cfg is None or not isinstance(env.action_space, gym.spaces.Box) or env.action_space.shape != (3,):
            raise ValueError(f"the assist {self.name} wraps a sonobot UltrasoundScanEnv (or a stack on one), got {type(base).__name__}")
        if cfg.action_mode != "force":
            raise ValueError(f"the assist {self.name} changes a force command, but the env's action mode is {cfg.action_mode!r}, not 'force'")
        self.bound = float(env.action_space.high[0])
        self.force_scale = float(base.action_space.high[0]) / self.bound
        self.agent_hz = float(cfg.agent_hz)
        self.info: dict | None = None
        """The info of the last reset or step (None before the first reset)."""
        self.restart()

    def restart(self) -> None:
        """Forget the episode (called by :meth:`reset`); nothing to forget by default."""

    def finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        """The action to pass on instead of `action` (in the wrapped stack's units), `info`
        being the info of the last step; ValueError unless `info` holds :attr:`info_keys`.
        :meth:`action` calls it with the info the wrapper kept; the same array comes back
        where the assist leaves the action alone."""
        check_info(info, self.info_keys, f"the assist {self.name}")
        return self._finish(action, info)

    def _finish(self, action: np.ndarray, info: dict) -> np.ndarray:
        """:meth:`finish` after the check of `info`."""
        raise NotImplementedError

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.restart()
        self.info = info
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(self.action(action))
        self.info = info
        return obs, reward, terminated, truncated, info

    def action(self, action):
        if self.info is None:
            raise RuntimeError(f"the assist {self.name}: call reset() before step()")
        return self.finish(action, self.info)
