"""``sonobot demo``: a few seeded episodes on the default world, a labelled video and a force plot each.

Runs the shipped trained policy when the package carries one (``sonobot/pretrained``),
otherwise the privileged scripted scan (the probe driven to the phantom with knowledge
of the true target). ``--us-search`` finishes the policy's command with the search on the
US similarity (the assist :mod:`sonobot.env.assists.search`; e.g. ``--phantom spine``, a phantom the shipped
phantom-1 policy was not trained on). An episode ends ``--after-success`` seconds (3) after its
first success, or at the time limit. Writes ``episode_<k>.mp4`` (:mod:`sonobot.viz.video`:
policy camera, third-person view, US image, force trace, with time, force and phase) and
``force_<k>.png`` into the output folder, with ``summary.json``, ``episodes.csv`` and
``traces.csv`` for ``sonobot report`` (:mod:`sonobot.viz.record`), and prints a success summary
naming the policy by how it was made (:mod:`sonobot.agents.provenance`).
"""

from __future__ import annotations

import time
from pathlib import Path

import gymnasium as gym
import numpy as np

DEFAULT_OUT = "demo_output"
AFTER_SUCCESS_S = 3.0
"""Simulated seconds an episode goes on imaging after its first success: enough to see the image
held, without the rest of the 20 s budget (which would more than double the demo's time)."""


class EndAfterSuccess(gym.Wrapper):
    """Truncates an episode `seconds` of simulated time after its first success (``info["is_success"]``)."""

    def __init__(self, env: gym.Env, seconds: float) -> None:
        super().__init__(env)
        if not seconds >= 0:
            raise ValueError(f"--after-success must be >= 0 s (inf: never), got {seconds!r}")
        self.seconds = float(seconds)
        self._success_at = None

    def reset(self, **kwargs):
        self._success_at = None
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if info["is_success"] and self._success_at is None:
            self._success_at = info["time_s"]
        truncated = truncated or (self._success_at is not None and info["time_s"] - self._success_at >= self.seconds - 1e-9)
        return obs, reward, terminated, truncated, info


def add_arguments(parser) -> None:
    parser.add_argument("--episodes", type=int, default=3, help="number of seeded episodes (>= 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--out", default=DEFAULT_OUT, help="output folder")
    parser.add_argument("--phantom", default=None, help="phantom name, 'random' or 'any' (default: the policy's training world)")
    parser.add_argument("--seconds", type=float, default=20.0, help="episode time limit (simulated s)")
    parser.add_argument("--after-success", type=float, default=AFTER_SUCCESS_S, metavar="S",
                        help=f"end an episode S simulated seconds after its first success (default {AFTER_SUCCESS_S:g}; inf: at --seconds)")
    parser.add_argument("--controller", choices=("auto", "policy", "scripted"), default="auto",
                        help="auto: the policy if present, else the scripted scan")
    from sonobot.agents.policy import DEFAULT_POLICY

    parser.add_argument("--policy", default=DEFAULT_POLICY,
                        help="a shipped policy (us_ppo, the default: the SR state, the US image and the force, an imitation warm start fine-tuned by PPO; "
                             "general: an imitation warm start on the SR state alone, phantoms 1-3 and the spine, moving and occluded too; "
                             "phantom1: an imitation warm start on phantom 1) or a checkpoint or ensemble folder")
    from sonobot.agents.finishers import BY_NAME

    BY_NAME["us_search"].add_arguments(parser)


def _setup(args):
    """(env, act(obs, info) -> action, what acts and how it was made, report label) for the chosen controller."""
    import gymnasium as gym

    import sonobot.env  # noqa: F401  (registers the ids)
    from sonobot.agents.policy import load_shipped_policy, names_shipped_policy, policy_or_shipped
    from sonobot.agents.finishers import BY_NAME, check_fits
    from sonobot.agents.provenance import describe_policy
    from sonobot.env.assists import USSearch
    from sonobot.viz.record import run_label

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
        what = f"shipped policy {args.policy!r}" if shipped else f"policy {args.policy}"
        what += f" ({describe_policy(policy)})"
        if args.us_search:
            check_fits(policy, {"us_search": config})
        env = policy.make_env(**options)
        if args.us_search:
            env = USSearch(env, config)
            what += " and the US search"
        label = run_label(False, ["us_search"] if args.us_search else [])
        return env, policy.act, what, label
    if args.us_search:
        raise ValueError(f"--us-search finishes a policy's command, and this installation does not ship the policy {args.policy!r}")
    if args.controller == "policy":
        raise ValueError(f"this installation does not ship the policy {args.policy!r}; use --controller scripted")
    from sonobot.baselines.scripted import PrivilegedController

    env = gym.make("sonobot/UltrasoundScan-v0", **options)
    ctrl = PrivilegedController(env.unwrapped, rng=np.random.default_rng(args.seed))
    return env, (lambda obs, info: ctrl.act(info)), "privileged scripted scan (knows the target)", run_label(True, [])


def run(args) -> int:
    from sonobot.evaluation import run_episode, summarize
    from sonobot.viz.plots import force_plot
    from sonobot.viz.record import write_run
    from sonobot.viz.video import EpisodeRecorder, mp4_available

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    out = Path(args.out)
    env, act, name, label = _setup(args)  # bad input is refused before anything is written
    env = EndAfterSuccess(env, args.after_success)
    out.mkdir(parents=True, exist_ok=True)
    print(f"sonobot demo: {args.episodes} episode(s) with the {name}")
    if not mp4_available():
        print("  imageio-ffmpeg is not installed: writing GIFs (half size, every other frame) instead of MP4")
    recorder = EpisodeRecorder(env, out, videos=args.episodes, heading=name)
    results = []
    t_wall = time.perf_counter()
    for k in range(args.episodes):
        result = run_episode(recorder, act, args.seed + k)
        results.append(result)
        trace = recorder.traces[-1]
        status = f"success at {result.time_to_image_s:.1f} s" if result.success else "no success"
        force_plot(out / f"force_{k}.png", [trace.time_s], [trace.normal_force], [trace.desired_force],
                   f"episode {k} ({result.phantom}, seed {result.seed}): {status}")
        extra = f", force while imaging {result.force_mean:.1f} ± {result.force_std:.1f} N" if np.isfinite(result.force_mean) else ""
        print(f"  episode {k}: {result.phantom:<9} {status}{extra}, safety: {result.safety_violation or 'ok'}")
    recorder.close()
    summary = summarize(results)
    write_run(out, summary, results, recorder.traces, label=label, made=name)
    print(f"success {sum(r.success for r in results)}/{args.episodes} ({time.perf_counter() - t_wall:.0f} s wall)")
    print(f"wrote videos ({', '.join(t.video for t in recorder.traces)}), force plots and summary.json to {out.resolve()}")
    return 0
