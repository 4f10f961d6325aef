"""Seeded privileged-controller episodes recorded step by step (test helper).

:func:`record` replays a few seeded episodes of the privileged controller and returns, per
step, what a trajectory is made of: joint angles, measured force, reward, both similarities,
the lateral reading, and sums of the US image and of the camera frame.
``tests/env/trajectory_main.npz`` holds the recording of main at 16014ce (``python
tests/env/trajectory.py tests/env/trajectory_main.npz``), so a faster code path can be checked
against the code that made the committed results.
"""

from __future__ import annotations

import sys

import numpy as np

CASES = (("phantom1", 0, "static"), ("random", 3, "breathing"), ("phantom3", 5, "static"))
"""(phantom, seed, motion) of each recorded episode."""
STEPS = 70
"""Steps per episode: the approach, landing and the press on the target."""


def record(cases=CASES, steps: int = STEPS, reference: bool = False, **env_options) -> dict[str, np.ndarray]:
    """One (len(cases) * steps, ...) array per recorded quantity; `reference`: the arm runs its
    numpy reference loop (``ArmController.reference``); `env_options` go to the env."""
    import gymnasium as gym

    import sonobot.env  # noqa: F401  (registers the env)
    from sonobot.baselines.scripted import PrivilegedController

    rows: dict[str, list] = {k: [] for k in ("q", "force", "reward", "similarity", "seen", "lateral", "us_sum", "frame_sum")}
    for phantom, seed, motion in cases:
        env = gym.make("sonobot/UltrasoundScan-v0", phantom=phantom, motion=motion, **env_options)
        _, info = env.reset(seed=seed)
        env.unwrapped.arm.reference = reference
        ctrl = PrivilegedController()
        for _ in range(steps):
            obs, reward, terminated, truncated, info = env.step(ctrl.act(info))
            rows["q"].append(info["joint_positions"])
            rows["force"].append(info["contact_force"])
            rows["reward"].append(reward)
            rows["similarity"].append(info["privileged"]["us_similarity"])
            rows["seen"].append(info["us_similarity"])
            rows["lateral"].append(info["us_lateral_offset"])
            rows["us_sum"].append(int(env.unwrapped.us_image.sum(dtype=np.int64)))
            rows["frame_sum"].append(int(obs.sum(dtype=np.int64)))
            if terminated or truncated:
                _, info = env.reset()
        env.close()
    return {k: np.asarray(v) for k, v in rows.items()}


if __name__ == "__main__":
    np.savez_compressed(sys.argv[1], **record())
