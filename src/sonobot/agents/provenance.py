"""How a trained policy was made, read from its checkpoint's ``run.json``, in words.

A policy is named by how it was made, never by the algorithm it was set up for: the shipped
policies are behaviour cloning + DAgger of the privileged controller with 0 PPO steps
(``"timesteps": 0``), and calling them "PPO policies" would mislead.

>>> made = {"timesteps": 0, "config": {"bc": {"episodes": 60, "dagger_rounds": 8}}}
>>> describe_run(made)
'imitation of the privileged controller (behaviour cloning on 60 demonstrations + 8 DAgger rounds), 0 PPO steps'
>>> describe_run({"timesteps": 30000, "config": {"bc": {"episodes": 0, "dagger_rounds": 0}}})
'PPO, 30000 steps'
>>> describe_run({"timesteps": 20000, "ppo_steps": 20000, "imitation_steps": None, "config": {"init_from": "general"}})
'PPO, 20000 steps, fine-tuned from general'
>>> describe_run({"timesteps": 100, "config": {"init_from": "runs/bc/checkpoints/step_0"}, "warm_start": made})
'PPO, 100 steps, fine-tuned from its warm start: imitation of the privileged controller (behaviour cloning on 60 demonstrations + 8 DAgger rounds)'
"""

from __future__ import annotations

import json
from pathlib import Path


def describe_run(meta: dict) -> str:
    """Words for a checkpoint's run metadata (``run.json``): PPO steps, imitation warm start, fine-tuning."""
    if not isinstance(meta, dict) or not isinstance(meta.get("config"), dict):
        raise ValueError(f"run metadata needs an integer 'timesteps' and a 'config', got {meta!r}")
    from sonobot.agents.rundir import WARM_START_KEY, run_steps

    try:
        ppo, _ = run_steps(meta)  # ppo_steps, or an older run.json's timesteps
    except ValueError:
        raise ValueError(f"run metadata needs an integer 'timesteps' and a 'config', got {meta!r}") from None
    cfg = meta["config"]
    bc = cfg.get("bc") or {}
    demos, rounds = int(bc.get("episodes", 0) or 0), int(bc.get("dagger_rounds", 0) or 0)
    parts = [f"behaviour cloning on {demos} demonstrations"] if demos else []
    parts += [f"{rounds} DAgger rounds"] if rounds else []
    imitation = f"imitation of the privileged controller ({' + '.join(parts)})" if parts else ""
    if imitation:
        text = f"{imitation}, {ppo} PPO steps" if ppo == 0 else f"{imitation} + {ppo} PPO steps"
    else:
        text = f"PPO, {ppo} steps"
    warm = meta.get(WARM_START_KEY)
    if isinstance(warm, dict):  # an export of a fine-tune whose warm start does not ship: named by how it was made
        text += f", fine-tuned from its warm start: {describe_run(warm).removesuffix(', 0 PPO steps')}"
    elif cfg.get("init_from"):
        text += f", fine-tuned from {cfg['init_from']}"
    return text


def describe_folder(folder: str | Path) -> str:
    """How the policy in a checkpoint or ensemble folder was made, from its ``run.json`` files
    alone (no model is loaded); an ensemble names its members'. ValueError naming the file
    that is missing or unreadable."""
    folder = Path(folder)
    spec = folder / "ensemble.json"  # sonobot.agents.policy.ENSEMBLE_FILE
    if spec.exists():
        try:
            members = [folder / m for m in json.loads(spec.read_text())["members"]]
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ValueError(f"policy ensemble {folder}: cannot read {spec.name}: {exc}") from None
        made = [describe_folder(m) for m in members]
        if len(set(made)) == 1:
            return f"mean action of {len(made)} policies, each {made[0]}"
        return f"mean action of {len(made)} policies: " + "; ".join(made)
    path = folder / "run.json"
    try:
        meta = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"policy {folder}: cannot read {path.name}: {exc}") from None
    return describe_run(meta)


def describe_policy(policy) -> str:
    """How a loaded policy (:class:`~sonobot.agents.policy.TrainedPolicy` or
    :class:`~sonobot.agents.policy.EnsemblePolicy`) was made: :func:`describe_folder` of its folder."""
    return describe_folder(policy.path)
