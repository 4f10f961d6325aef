"""Assists: Gymnasium ActionWrappers that finish a policy's F2D command from what the sensors
read (:mod:`sonobot.env.assists.base`), composed from a list in a config.

Each entry of the list is a dict ``{"name": NAME, **settings}``: NAME a key of :data:`ASSISTS`,
the settings fields of its config dataclass. The first entry acts first on the policy's action
(it is the outermost wrapper), as the switches of ``sonobot evaluate`` chain them
(:mod:`sonobot.agents.finishers`)::

    env = apply_assists(policy.make_env(), [{"name": "sweep", "force_n": 3.0}, {"name": "us_centre"}])

* ``sweep`` (:mod:`~sonobot.env.assists.sweep`): a lateral force turning in a circle in contact;
* ``us_search`` (:mod:`~sonobot.env.assists.search`): a search on the US similarity;
* ``us_centre`` (:mod:`~sonobot.env.assists.centre`): the target centred along the array by the US image;
* ``ease_press`` (:mod:`~sonobot.env.assists.ease`): the press eased while the probe is stuck;
* ``across_gain`` (:mod:`~sonobot.env.assists.across`): a higher gain across the array in contact.
"""

from __future__ import annotations

from dataclasses import asdict, fields
from typing import Any

import gymnasium as gym

from sonobot.env.assists.across import AcrossConfig, AcrossGain
from sonobot.env.assists.base import Assist, StillGate, check_info, check_number
from sonobot.env.assists.centre import CentreConfig, USCentrer
from sonobot.env.assists.ease import EaseConfig, PressEaser
from sonobot.env.assists.search import SearchConfig, USSearch
from sonobot.env.assists.sweep import Sweep, SweepConfig

ASSISTS: dict[str, tuple[type, type[Assist]]] = {
    cls.name: (cls.config_class, cls) for cls in (Sweep, USSearch, USCentrer, PressEaser, AcrossGain)
}
"""name -> (config dataclass, wrapper class), in the order ``sonobot evaluate`` chains them."""


def assist_config(entry: dict[str, Any]):
    """(name, config) of one list entry ``{"name": NAME, **settings}``; ValueError naming what
    is wrong: not a dict, an unknown name, unknown fields or bad values."""
    if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
        raise ValueError(f"an assist is a dict with its 'name' (one of {sorted(ASSISTS)}) and its settings, got {entry!r}")
    name = entry["name"]
    if name not in ASSISTS:
        raise ValueError(f"no assist is called {name!r}; assists: {', '.join(ASSISTS)}")
    config_class = ASSISTS[name][0]
    settings = {k: v for k, v in entry.items() if k != "name"}
    known = {f.name for f in fields(config_class)}
    unknown = sorted(set(settings) - known)
    if unknown:
        raise ValueError(f"the assist {name} has no setting(s) {unknown}; its settings: {sorted(known)}")
    if "amplitude_mm" in settings and isinstance(settings["amplitude_mm"], list):
        settings["amplitude_mm"] = tuple(settings["amplitude_mm"])  # JSON and TOML give lists
    return name, config_class(**settings)


def assist_entry(name: str, config) -> dict[str, Any]:
    """The list entry of the assist `name` with `config` (the inverse of :func:`assist_config`)."""
    return {"name": name, **asdict(config)}


def apply_assists(env: gym.Env, assists: list[dict[str, Any]]) -> gym.Env:
    """`env` wrapped in the assists of the list `assists` (see the module); the first entry acts
    first. Every entry is checked before anything is wrapped (ValueError naming the entry)."""
    if not isinstance(assists, (list, tuple)):
        raise ValueError(f"assists must be a list of dicts ({{'name': ..., settings}}), got {type(assists).__name__}")
    made = [assist_config(entry) for entry in assists]
    for name, config in reversed(made):
        env = ASSISTS[name][1](env, config)
    return env


__all__ = [
    "ASSISTS",
    "AcrossConfig",
    "AcrossGain",
    "Assist",
    "CentreConfig",
    "EaseConfig",
    "PressEaser",
    "SearchConfig",
    "StillGate",
    "Sweep",
    "SweepConfig",
    "USCentrer",
    "USSearch",
    "apply_assists",
    "assist_config",
    "assist_entry",
    "check_info",
    "check_number",
]
