"""``sonobot experiment spine``: the lumbar-spine phantom (paper Fig. 9).

The target of R_lesion is the vertebra template of the spine phantom (the environment
builds it from the phantom, as for the lesions). The trained policy is evaluated without
retraining (default: the shipped `phantom1`, trained on phantom 1; a policy whose training
drew the spine is refused), and optionally a policy
retrained on the spine (``--retrained CKPT`` from ``sonobot train --phantom spine``).
``--us-search`` adds the policy not retrained with the search on the US similarity of
:mod:`sonobot.env.assists.search` finishing its command. Writes ``results/spine.json`` (success
rate etc. per policy), ``results/spine_episodes.csv`` (one row per policy and episode) and
``results/spine.png`` (the US image at the first success of a few episodes, beside the
template).

The phantom holds three identical vertebrae 50 mm apart along its x; the env's success (a
stable image like the template) is met over any of them. ``on_target_rate`` counts the
successes with the probe nearer the middle vertebra, the target, than either neighbour.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.utils.timing import machine, write_csv, write_json

PHANTOM = "spine"


def on_target_radius_mm() -> float:
    """Half the distance (mm, lateral) from the target region of the spine phantom to the
    nearest other region of its size and kind (the neighbouring vertebra's spinous process)."""
    from sonobot.sim.phantoms import PHANTOMS

    spec = PHANTOMS[PHANTOM]
    target = spec.regions[spec.target_region]
    twins = [r for r in spec.regions if r is not target and r.kind == target.kind and r.half_extents == target.half_extents]
    return 0.5 * 1e3 * min(float(np.hypot(r.center[0] - target.center[0], r.center[1] - target.center[1])) for r in twins)


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment spine`` (``us_search``/``us_search_settings``: the search's switch and settings)."""

    policy: str = "phantom1"
    """The policy not retrained on the spine: a shipped one's name or a checkpoint folder whose training
    draws held no spine (the shipped default's do: refused)."""
    retrained: str | None = None
    """A policy trained on the spine phantom (optional)."""
    episodes: int = 100
    """Episodes per policy."""
    seed: int = 3000
    """Seed of the first episode."""
    examples: int = 4
    """Episodes whose US image goes into the PNG."""
    out_dir: str = "results"
    """Folder to write spine.json, spine_episodes.csv and spine.png into."""


def add_arguments(parser) -> None:
    from sonobot.agents.finishers import BY_NAME, SEARCH_HELP

    BY_NAME["us_search"].add_arguments(parser, f"also evaluate the policy not retrained with {SEARCH_HELP}")
    add_config_arguments(parser, Config)


def evaluate_on_spine(policy, episodes: int, seed: int, examples: int, search=None) -> tuple[dict, list, list[np.ndarray], np.ndarray]:
    """Summary over seeded episodes, their results (``EpisodeResult``), the US image at the
    first success of the first `examples` successful episodes, and the template. `search`: the
    :class:`sonobot.env.assists.SearchConfig` of a search finishing the policy's command (None: none)."""
    from sonobot.env.assists import USSearch
    from sonobot.evaluation import EpisodeResult, run_episode, summarize

    env = policy.make_env(phantom=PHANTOM, terminate_on_success=True)
    if search is not None:
        env = USSearch(env, search)
    act = policy.act
    images: list[np.ndarray] = []
    results: list[EpisodeResult] = []
    for k in range(episodes):
        res = run_episode(env, act, seed + k)
        results.append(res)
        if res.success and len(images) < examples:
            images.append(env.unwrapped.us_image.copy())
    template = env.unwrapped._matcher().template  # the vertebra template of the last episode
    target = np.asarray(env.unwrapped.world.phantom.target_surface_point[:2]) * 1e3
    env.close()
    summary = summarize(results)
    failed = [r for r in results if not r.success]
    # where the failed episodes ended, in the phantom frame: beside the target, or where
    # the target of a training phantom would be
    summary["target_mm"] = [round(float(v), 1) for v in target]
    radius = on_target_radius_mm()
    summary["on_target_radius_mm"] = round(radius, 1)
    summary["on_target_rate"] = round(sum(r.success and r.final_offset_mm < radius for r in results) / len(results), 4)
    ends = np.median([[r.final_probe_x_mm, r.final_probe_y_mm] for r in failed], axis=0) if failed else None
    summary["failed_final_probe_mm"] = None if ends is None else [round(float(v), 1) for v in ends]
    return summary, results, images, template


def plot(panels: dict[str, list[np.ndarray]], template: np.ndarray, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = 1 + max((len(v) for v in panels.values()), default=0)
    fig, axes = plt.subplots(len(panels), n, figsize=(2.6 * n, 2.8 * len(panels)), squeeze=False)
    for i, (name, images) in enumerate(panels.items()):
        axes[i, 0].imshow(template, cmap="gray", vmin=0, vmax=255)
        axes[i, 0].set_title("template")
        for j in range(1, n):
            if j - 1 < len(images):
                axes[i, j].imshow(images[j - 1], cmap="gray", vmin=0, vmax=255)
                axes[i, j].set_title(f"{name}: success {j}", fontsize=8)
        for ax in axes[i]:
            ax.axis("off")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def trained_phantoms(cfg) -> set[str]:
    """The phantoms a training config's env and variants draw from ("any", "random", ... expanded)."""
    from sonobot.sim.phantoms import PHANTOM_SETS

    names = {cfg.env_options.get("phantom", "phantom1")} | {v["phantom"] for v in cfg.env_variants or () if "phantom" in v}
    return {p for n in names for p in PHANTOM_SETS.get(n, (n,))}


def run(args) -> int:
    from sonobot.agents.policy import load_policy, policy_or_shipped
    from sonobot.agents.finishers import BY_NAME, check_fits
    from sonobot.evaluation import results_rows

    config_from_args(args, Config)
    if args.episodes < 1 or args.examples < 0:
        raise ValueError(f"--episodes must be >= 1 and --examples >= 0, got {args.episodes}, {args.examples}")
    config = BY_NAME["us_search"].config_from_args(args)
    base = policy_or_shipped(args.policy)
    seen = trained_phantoms(base.config)
    if PHANTOM in seen:
        raise ValueError(f"--policy {args.policy}: its training drew the spine ({', '.join(sorted(seen))}), so it is not "
                         f"'not retrained': give one trained without it (phantom1), and this one as --retrained")
    runs = {"not retrained": (base, None)}
    if args.us_search:
        check_fits(base, {"us_search": config})  # before any episode runs
        runs["not retrained + US search"] = (base, config)
    if args.retrained:
        runs["retrained"] = (load_policy(args.retrained), None)
    summary, panels, template, episodes = {}, {}, None, []
    for name, (policy, search) in runs.items():
        s, results, images, template = evaluate_on_spine(policy, args.episodes, args.seed, args.examples, search)
        episodes += [{"policy": name, **row} for row in results_rows(results)]
        summary[name] = {**s, "policy": str(policy.path), "trained_on": policy.config.env_options.get("phantom", "phantom1")}
        if search is not None:
            summary[name]["us_search"] = asdict(search)
        panels[name] = images
        print(f"{name:<26} success {100 * s['success_rate']:5.1f}% (on the target vertebra {100 * s['on_target_rate']:5.1f}%)  "
              f"efficiency {s['efficiency_mean']}  violations {s['safety_violations']}  "
              f"failed episodes end at {s['failed_final_probe_mm']} mm (target {s['target_mm']} mm, phantom frame)")
    summary["seed"] = args.seed
    summary["machine"] = machine()
    out = Path(args.out_dir)
    write_json(out / "spine.json", summary)
    write_csv(out / "spine_episodes.csv", episodes)
    plot(panels, template, out / "spine.png")
    print(f"wrote {out / 'spine.json'}, {out / 'spine_episodes.csv'} and {out / 'spine.png'}")
    return 0
