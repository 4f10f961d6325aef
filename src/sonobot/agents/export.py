"""``sonobot export``: a training checkpoint as a policy folder to ship or deploy.

A checkpoint of ``sonobot train`` holds what resumes training: its model.zip carries the Adam
moments of every weight (two thirds of a PPO fine-tune's 6.5 MB). A policy folder needs the
policy alone. The export keeps the weights, the observation normalization, run.json (PPO and
imitation steps included) and the SR model or US encoder the pipeline reads, and gives the
model a fresh optimizer. A fine-tune's run.json names the policy it started from (``init_from``);
where that is a folder, not a shipped policy, the export's run.json also holds that folder's
run.json (under ``warm_start``), so the folder's training record travels with it. Its
deterministic actions are those of the checkpoint, which the export checks on observations
drawn from the model's observation space before it writes the folder. An export still serves
as ``--init-from``: training from it starts a new Adam, as a warm start's first PPO update does.

    sonobot export results/runs/us/us_s1/checkpoints/step_204800 --out src/sonobot/pretrained/us_ppo
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from sonobot.agents.rundir import WARM_START_KEY, atomic_write_text, warm_start_meta

CHECKS = 64
"""Observations on which the exported policy's actions must equal the checkpoint's."""


def add_arguments(parser) -> None:
    parser.add_argument("checkpoint", help="a checkpoint folder of `sonobot train` (model.zip, vecnormalize.pkl, run.json), "
                                           "or a shipped policy's name")
    parser.add_argument("--out", required=True, help="the policy folder to write (must not exist)")
    parser.add_argument("--readme", default=None, metavar="FILE", help="a README.md to put in the folder (how the policy was made)")


def _fresh_optimizer(model) -> None:
    """Replace the policy's optimizer (and its moments) by a new one of the same class and settings."""
    policy = model.policy
    policy.optimizer = policy.optimizer_class(policy.parameters(), lr=model.lr_schedule(1.0), **policy.optimizer_kwargs)


def _same_actions(a, b, space, seed: int = 0) -> bool:
    """Whether the TrainedPolicies `a` and `b` act alike on CHECKS observations drawn from `space`."""
    space.seed(seed)
    for _ in range(CHECKS):
        obs = space.sample()
        if not np.array_equal(a.predict(obs), b.predict(obs)):
            return False
    return True


def _with_warm_start(meta: dict) -> dict:
    """`meta` (a run.json) holding, where its run was fine-tuned from a folder rather than a shipped
    policy, that folder's run.json under WARM_START_KEY: the export then carries its whole training record."""
    from sonobot.agents.policy import SHIPPED_POLICIES

    init_from = meta["config"].get("init_from")
    if not init_from or init_from in SHIPPED_POLICIES or WARM_START_KEY in meta:
        return meta
    return dict(meta, **{WARM_START_KEY: _with_warm_start(warm_start_meta(meta))})


def export_policy(checkpoint: str | Path, out: str | Path, readme: str | Path | None = None) -> Path:
    """Write the policy of `checkpoint` (a folder or a shipped name) as the folder `out` (see the
    module docstring). Refuses an ensemble, an existing `out` and a missing README before it writes;
    a folder that fails the action check is removed and reported."""
    from sonobot.agents.policy import EnsemblePolicy, TrainedPolicy, policy_or_shipped

    out = Path(out)
    if out.exists():
        raise ValueError(f"--out {out} exists already: give a new folder")
    if readme is not None and not Path(readme).is_file():
        raise ValueError(f"--readme {readme} is not a file")
    source = policy_or_shipped(str(checkpoint))
    if isinstance(source, EnsemblePolicy):
        raise ValueError(f"{checkpoint} is an ensemble: export its members one by one (sonobot ensemble rebuilds it)")
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    shutil.copy2(source.path / "vecnormalize.pkl", tmp / "vecnormalize.pkl")
    meta = json.loads((source.path / "run.json").read_text())
    if (whole := _with_warm_start(meta)) is meta:
        shutil.copy2(source.path / "run.json", tmp / "run.json")  # as it was, byte for byte
    else:
        atomic_write_text(tmp / "run.json", json.dumps(whole, indent=2))
    for extra, name in ((source.sr_path, "sr.pt"), (source.us_path, "us.pt")):
        if extra:
            shutil.copy2(extra, tmp / name)
    if readme is not None:
        shutil.copy2(readme, tmp / "README.md")
    _fresh_optimizer(source.model)
    source.model.save(tmp / "model.zip")
    from sonobot.agents.asymmetric import actor_space

    if not _same_actions(TrainedPolicy(tmp), source, actor_space(source.model)):
        shutil.rmtree(tmp)
        raise ValueError(f"the export of {checkpoint} acts unlike it: nothing written")
    tmp.rename(out)
    return out


def run(args) -> int:
    out = export_policy(args.checkpoint, args.out, args.readme)
    size = sum(f.stat().st_size for f in out.iterdir())
    print(f"wrote the policy of {args.checkpoint} to {out} ({size / 1e6:.1f} MB)")
    return 0
