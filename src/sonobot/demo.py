"""``sonobot demo``: a few seeded episodes on the default world, a video and a force plot each.

Runs the shipped trained policy when the package carries one (``sonobot/pretrained``),
otherwise the privileged scripted scan (the probe driven to the phantom with knowledge
of the true target). ``--us-search`` finishes the policy's command with the search on the
US similarity (the assist :mod:`sonobot.env.assists.search`; e.g. ``--phantom spine``, a phantom the shipped
phantom-1 policy was not trained on). Writes ``episode_<k>.gif`` (camera view | US image | force trace)
and ``force_<k>.png`` into the output folder, and prints a success summary.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

DEFAULT_OUT = "demo_output"


def add_arguments(parser) -> None:
    parser.add_argument("--episodes", type=int, default=3, help="number of seeded episodes (>= 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--out", default=DEFAULT_OUT, help="output folder")
    parser.add_argument("--phantom", default=None, help="phantom name, 'random' or 'any' (default: the policy's training world)")
    parser.add_argument("--seconds", type=float, default=20.0, help="episode time limit (simulated s)")
    parser.add_argument("--controller", choices=("auto", "policy", "scripted"), default="auto",
                        help="auto: the policy if present, else the scripted scan")
    parser.add_argument("--policy", default="phantom1",
                        help="a shipped policy (phantom1, the default; general: phantoms 1-3 and the spine, moving and occluded too; ensemble: the mean of three policies trained like general) "
                             "or a checkpoint or ensemble folder")
    from sonobot.agents.finishers import BY_NAME

    BY_NAME["us_search"].add_arguments(parser)


def _setup(args):
    """(env, act(obs, info) -> action, description) for the chosen controller."""
    import gymnasium as gym

    import sonobot.env  # noqa: F401  (registers the ids)
    from sonobot.agents.policy import load_shipped_policy, names_shipped_policy, policy_or_shipped
    from sonobot.agents.finishers import BY_NAME, check_fits
    from sonobot.env.assists import USSearch

    config = BY_NAME["us_search"].config_from_args(args)
    if args.us_search and args.controller == "scripted":
        raise ValueError("--us-search finishes a policy's command: it has no use with --controller scripted")
    options = {"max_episode_seconds": args.seconds}
    if args.phantom is not None:
        options["phantom"] = args.phantom
    policy = None
    if args.controller in ("auto", "policy"):
        shipped = names_shipped_policy(args.policy)
        # auto falls back to the scripted scan only where a shipped policy is missing; a folder must load
        policy = load_shipped_policy(args.policy) if shipped else policy_or_shipped(args.policy)
    if policy is not None:
        what = f"shipped PPO policy {args.policy!r}" if shipped else f"PPO policy {args.policy}"
        if args.us_search:
            check_fits(policy, {"us_search": config})
        env = policy.make_env(render_mode="rgb_array", **options)
        if args.us_search:
            env = USSearch(env, config)
            what += " and the US search"
        return env, policy.act, what
    if args.us_search:
        raise ValueError(f"--us-search finishes a policy's command, and this installation does not ship the policy {args.policy!r}")
    if args.controller == "policy":
        raise ValueError(f"this installation does not ship the policy {args.policy!r}; use --controller scripted")
    from sonobot.baselines.scripted import PrivilegedController

    env = gym.make("sonobot/UltrasoundScan-v0", render_mode="rgb_array", **options)
    ctrl = PrivilegedController(env.unwrapped, rng=np.random.default_rng(args.seed))
    return env, (lambda obs, info: ctrl.act(info)), "privileged scripted scan"


def _force_plot(times, forces, band, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3))
    ax.axhspan(band.min_force, band.max_force, color="g", alpha=0.12, label="safe band")
    ax.axhline(20.0, color="r", lw=0.8, label="hard limit")
    ax.plot(times, forces, lw=1.2, label="normal force")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_ylim(-0.5, 22)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(args) -> int:
    import imageio.v2 as imageio

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    out = Path(args.out)
    env, act, name = _setup(args)  # bad input is refused before anything is written
    out.mkdir(parents=True, exist_ok=True)
    band = env.unwrapped.cfg.success
    print(f"sonobot demo: {args.episodes} episode(s) with the {name}")
    successes = 0
    t_wall = time.perf_counter()
    for k in range(args.episodes):
        obs, info = env.reset(seed=args.seed + k)
        frames, times, forces = [env.render()], [0.0], [info["normal_force"]]
        first_success = None
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(act(obs, info))
            done = terminated or truncated
            frames.append(env.render())
            times.append(info["time_s"])
            forces.append(info["normal_force"])
            if info["is_success"] and first_success is None:
                first_success = info["time_s"]
        successes += first_success is not None
        imageio.mimsave(out / f"episode_{k}.gif", frames[::2], duration=0.2, loop=0)
        phantom = env.unwrapped.world.phantom.name
        status = f"success at {first_success:.1f} s" if first_success is not None else "no success"
        _force_plot(times, forces, band, out / f"force_{k}.png", f"episode {k} ({phantom}, seed {args.seed + k}): {status}")
        imaging = np.array(forces)[np.array(times) >= (first_success or np.inf)]
        extra = f", force while imaging {imaging.mean():.1f} ± {imaging.std():.1f} N" if imaging.size else ""
        print(f"  episode {k}: {phantom:<9} {status}{extra}, safety: {info['safety_violation'] or 'ok'}")
    env.close()
    print(f"success {successes}/{args.episodes} ({time.perf_counter() - t_wall:.0f} s wall)")
    print(f"wrote videos and force plots to {out.resolve()}")
    return 0
