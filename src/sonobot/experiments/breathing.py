"""``sonobot experiment breathing``: the learned policy on a breathing phantom and on the
lifting platform (paper Fig. 8).

The trained policy (default: the shipped one) runs seeded episodes, not ended at success,
on the phantom moving up and down with breathing (10 mm, 4 s period by default of
sonobot.sim.motion) and on the lifting platform. Per step: the normal force, the probe
height and the surface height. Statistics over the imaging phase (steps with a coupled
image and the force in the safe band, after the first success): mean and std of the normal
force (paper: 11.3 ± 4.8 N breathing, 12.1 N lifting). Writes ``results/breathing.json``,
``results/breathing_traces.csv`` and ``results/breathing.png``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.utils.timing import machine, write_csv, write_json

CASES = ("breathing", "lifting")
PAPER = {"breathing": "11.3 ± 4.8 N", "lifting": "12.1 N (mean)"}


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment breathing``."""

    policy: str | None = None
    """The policy: a shipped one's name (us_ppo, general, phantom1) or a checkpoint folder; none: the default shipped one."""
    episodes: int = 5
    """Episodes per case."""
    seconds: float = 40.0
    """Simulated seconds per episode."""
    seed: int = 2000
    """Seed of the first episode of each case."""
    out_dir: str = "results"
    """Folder to write breathing.json, breathing_traces.csv and breathing.png into."""


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def run_traces(policy, motion: str, seed: int, seconds: float) -> list[dict]:
    """One episode: a row per agent step."""
    env = policy.make_env(motion=motion, max_episode_seconds=seconds)
    obs, info = env.reset(seed=seed)
    rows, done, success = [], False, False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
        done = terminated or truncated
        success |= bool(info["is_success"])
        rows.append({"case": motion, "seed": seed, "t": info["time_s"], "normal_force": info["normal_force"],
                     "probe_z": float(info["probe_position"][2]), "surface_z": float(info["privileged"]["target_position"][2]),
                     "imaging": int(success and info["contact_ok"]), "safety": info["safety_violation"] or ""})
    env.close()
    return rows


def summarize(rows: list[dict]) -> dict:
    f = np.array([r["normal_force"] for r in rows if r["imaging"]])
    seeds = sorted({r["seed"] for r in rows})
    succeeded = [s for s in seeds if any(r["imaging"] for r in rows if r["seed"] == s)]
    return {"episodes": len(seeds), "episodes_imaging": len(succeeded), "imaging_steps": int(f.size),
            "force_mean": round(float(f.mean()), 3) if f.size else None, "force_std": round(float(f.std()), 3) if f.size else None,
            "force_max": round(float(max(r["normal_force"] for r in rows)), 3),
            "safety_stops": sum(1 for r in rows if r["safety"])}


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(CASES), figsize=(6 * len(CASES), 6), sharex=True)
    for j, case in enumerate(CASES):
        mine = [r for r in rows if r["case"] == case and r["seed"] == min(r2["seed"] for r2 in rows if r2["case"] == case)]
        t = np.array([r["t"] for r in mine])
        axes[0, j].plot(t, [r["normal_force"] for r in mine], lw=1)
        axes[0, j].axhline(12.0, color="k", ls=":", lw=0.8)
        axes[0, j].set_title(f"{case} (first episode)")
        axes[0, j].set_ylabel("normal force (N)")
        axes[1, j].plot(t, 1000 * np.array([r["probe_z"] for r in mine]), label="probe")
        axes[1, j].plot(t, 1000 * np.array([r["surface_z"] for r in mine]), label="surface above target", ls="--")
        axes[1, j].set_ylabel("height (mm)")
        axes[1, j].set_xlabel("time (s)")
        axes[1, j].legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args) -> int:
    from sonobot.agents.policy import policy_or_shipped

    config_from_args(args, Config)
    if args.episodes < 1 or args.seconds <= 0:
        raise ValueError(f"--episodes must be >= 1 and --seconds > 0, got {args.episodes}, {args.seconds}")
    policy = policy_or_shipped(args.policy)
    rows = [r for case in CASES for k in range(args.episodes) for r in run_traces(policy, case, args.seed + k, args.seconds)]
    out = Path(args.out_dir)
    summary = {case: {**summarize([r for r in rows if r["case"] == case]), "paper": PAPER[case]} for case in CASES}
    summary.update(policy=str(policy.path), seed=args.seed, seconds=args.seconds, machine=machine())
    write_json(out / "breathing.json", summary)
    write_csv(out / "breathing_traces.csv", rows)
    plot(rows, out / "breathing.png")
    for case in CASES:
        s = summary[case]
        print(f"{case:<9} force {s['force_mean']} ± {s['force_std']} N over {s['imaging_steps']} imaging steps "
              f"({s['episodes_imaging']}/{s['episodes']} episodes imaging; paper {PAPER[case]})")
    print(f"wrote {out / 'breathing.json'}, {out / 'breathing_traces.csv'}, {out / 'breathing.png'}")
    return 0
