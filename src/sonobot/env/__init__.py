"""Gymnasium environments; every registered id is kept in :data:`ENV_IDS`."""

from __future__ import annotations

import gymnasium as gym

from sonobot.env.scan_env import ScanConfig, UltrasoundScanEnv
from sonobot.env.task import RewardConfig, SuccessConfig

ENTRY_POINT = "sonobot.env.scan_env:UltrasoundScanEnv"

# id suffix -> options; the default id is the paper's setting (F2D, RGB only, phantom 1, static)
VARIANTS: dict[str, dict] = {
    "UltrasoundScan-v0": {},
    "UltrasoundScanPosition-v0": {"action_mode": "position"},
    "UltrasoundScanRandom-v0": {"phantom": "random"},
    "UltrasoundScanMoving-v0": {"phantom": "random", "motion": "moving"},
    "UltrasoundScanBreathing-v0": {"motion": "breathing"},
    "UltrasoundScanInterference-v0": {"phantom": "random", "interference": "both"},
    "UltrasoundScanSpine-v0": {"phantom": "spine"},
    "UltrasoundScanSoft-v0": {"phantom": "random", "stiffness_range": (1.0, 6.0)},
}

ENV_IDS: list[str] = []
for _name, _kwargs in VARIANTS.items():
    _id = f"sonobot/{_name}"
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=ENTRY_POINT, kwargs=dict(_kwargs))
    ENV_IDS.append(_id)

__all__ = ["ENV_IDS", "VARIANTS", "ScanConfig", "UltrasoundScanEnv", "RewardConfig", "SuccessConfig"]
