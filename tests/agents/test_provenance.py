"""Policies are named by how they were made, read from their run metadata."""

import doctest
import json

import pytest

from sonobot.agents import provenance
from sonobot.agents.policy import SHIPPED_POLICIES, load_shipped_policy
from sonobot.agents.provenance import describe_folder, describe_policy, describe_run


def test_the_shipped_policies_are_imitation_with_no_ppo_steps():
    assert doctest.testmod(provenance).failed == 0
    for name in ("phantom1", "general"):
        text = describe_folder(SHIPPED_POLICIES[name])
        assert text.startswith("imitation of the privileged controller (behaviour cloning on") and text.endswith(", 0 PPO steps")
    assert describe_policy(load_shipped_policy("phantom1")) == describe_folder(SHIPPED_POLICIES["phantom1"])


def test_the_shipped_default_was_last_trained_by_ppo_and_the_shipped_folder_stays_small():
    from sonobot.agents.policy import DEFAULT_POLICY, PRETRAINED_DIR

    folder = SHIPPED_POLICIES[DEFAULT_POLICY]
    meta = json.loads((folder / "run.json").read_text())
    assert meta["ppo_steps"] > 0 and "imitation_steps" in meta  # PPO environment steps, apart from imitation
    assert describe_folder(folder).startswith(f"PPO, {meta['ppo_steps']} steps, fine-tuned from its warm start: imitation")
    assert meta["warm_start"]["ppo_steps"] == 0  # its warm start's run.json ships inside it
    assert (folder / "README.md").read_text().count("sonobot ") >= 3  # its recipe: the commands
    assert sum(f.stat().st_size for f in PRETRAINED_DIR.rglob("*") if f.is_file()) <= 20 * 2**20


def test_every_shipped_file_is_in_the_packages_data():
    import fnmatch
    import tomllib

    from sonobot.agents.policy import PRETRAINED_DIR

    package = PRETRAINED_DIR.parent
    patterns = tomllib.loads((package.parent.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["sonobot"]
    files = [f.relative_to(package).as_posix() for f in PRETRAINED_DIR.rglob("*") if f.is_file() and "__pycache__" not in f.parts]
    assert files and [f for f in files if not any(fnmatch.fnmatchcase(f, p) and f.count("/") == p.count("/") for p in patterns)] == []


def test_a_warm_start_then_ppo_and_a_fine_tune_are_told_apart():
    meta = {"timesteps": 5000, "config": {"bc": {"episodes": 10, "dagger_rounds": 0}, "init_from": "general"}}
    assert describe_run(meta) == "imitation of the privileged controller (behaviour cloning on 10 demonstrations) + 5000 PPO steps, fine-tuned from general"
    with pytest.raises(ValueError, match="integer 'timesteps'"):
        describe_run({"config": {}})


def test_a_folder_without_run_metadata_is_named(tmp_path):
    with pytest.raises(ValueError, match=f"policy {tmp_path}: cannot read run.json"):
        describe_folder(tmp_path)
