"""The run folder ``sonobot demo`` and ``sonobot evaluate --out`` write for ``sonobot report``.

Files (all plain text, beside the videos ``episode_<k>.mp4``)::

    summary.json   the figures (sonobot.evaluation.summarize), "label" (policy alone,
                   policy + assists, privileged controller), "made" (how the policy was made)
                   and "videos" (file names)
    episodes.csv   one row per episode (sonobot.evaluation.EpisodeResult)
    traces.csv     one row per step: episode, seed, phantom, time_s, normal_force_n,
                   desired_force_n, phase, us_similarity
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict
from pathlib import Path

SUMMARY_FILE = "summary.json"
EPISODES_FILE = "episodes.csv"
TRACES_FILE = "traces.csv"
TRACE_COLUMNS = ("episode", "seed", "phantom", "time_s", "normal_force_n", "desired_force_n", "phase", "us_similarity")

POLICY_ALONE = "policy alone"
WITH_ASSISTS = "policy + assists"
PRIVILEGED = "privileged controller"
LABELS: tuple[str, ...] = (POLICY_ALONE, WITH_ASSISTS, PRIVILEGED)
"""What acted in a run, as the report's table labels its rows."""


def run_label(privileged: bool, assists) -> str:
    """The label of a run: the privileged controller, or a policy alone or with the named assists."""
    if privileged:
        return PRIVILEGED
    assists = [a for a in assists if a]
    return f"{WITH_ASSISTS} ({', '.join(assists)})" if assists else POLICY_ALONE


def write_run(out: str | Path, summary: dict, results, traces, *, label: str, made: str) -> Path:
    """Write summary.json, episodes.csv and traces.csv of a run into `out`; returns summary.json's path.

    `results`: the episodes' :class:`~sonobot.evaluation.EpisodeResult`; `traces`: their
    :class:`~sonobot.viz.video.EpisodeTrace` (same order); `label`: :func:`run_label`;
    `made`: how the policy was made (:func:`sonobot.agents.provenance.describe_policy`)."""
    if len(results) != len(traces):
        raise ValueError(f"write_run needs one trace per episode, got {len(results)} results and {len(traces)} traces")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = [asdict(r) for r in results]
    with open(out / EPISODES_FILE, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) + ["video"])
        writer.writeheader()
        for row, trace in zip(rows, traces):
            writer.writerow({**row, "video": trace.video or ""})
    with open(out / TRACES_FILE, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(TRACE_COLUMNS)
        for k, t in enumerate(traces):
            for step in zip(t.time_s, t.normal_force, t.desired_force, t.phase, t.us_similarity):
                time_s, force, desired, phase, similarity = step
                writer.writerow([k, t.seed, t.phantom, f"{time_s:.2f}", f"{force:.3f}", f"{desired:.3f}", phase, f"{similarity:.3f}"])
    path = out / SUMMARY_FILE
    videos = [t.video for t in traces if t.video]
    path.write_text(json.dumps({**summary, "label": label, "made": made, "videos": videos}, indent=2, default=str))
    return path


def recording(env, args, policy, assists):
    """The :class:`~sonobot.viz.video.EpisodeRecorder` around `env` that ``sonobot evaluate
    --out DIR --video K`` records with (None without ``--out``); its ``label`` says what acts:
    `policy` alone or with the `assists` (finisher names). ValueError for a bad ``--video``."""
    if not isinstance(args.video, int) or args.video < 0:
        raise ValueError(f"--video must be a whole number of episodes >= 0, got {args.video!r}")
    if args.out is None:
        if args.video:
            raise ValueError("--video K records into a run folder: give --out DIR too")
        return None
    from sonobot.agents.policy import SHIPPED_POLICIES
    from sonobot.agents.provenance import describe_policy
    from sonobot.viz.video import EpisodeRecorder

    shipped = next((name for name, folder in SHIPPED_POLICIES.items() if Path(folder) == Path(policy.path)), None)
    what = f"shipped policy {shipped!r}" if shipped else f"policy {policy.path}"
    recorder = EpisodeRecorder(env, args.out, videos=args.video, heading=f"{what} ({describe_policy(policy)})")
    recorder.label = run_label(False, assists)
    return recorder
