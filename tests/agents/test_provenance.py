"""Policies are named by how they were made, read from their run metadata."""

import doctest

import pytest

from sonobot.agents import provenance
from sonobot.agents.policy import SHIPPED_POLICIES, load_shipped_policy
from sonobot.agents.provenance import describe_folder, describe_policy, describe_run


def test_the_shipped_policies_are_imitation_with_no_ppo_steps():
    assert doctest.testmod(provenance).failed == 0
    for name in ("phantom1", "general"):
        text = describe_folder(SHIPPED_POLICIES[name])
        assert text.startswith("imitation of the privileged controller (behaviour cloning on") and text.endswith(", 0 PPO steps")
    assert describe_folder(SHIPPED_POLICIES["ensemble"]).startswith("mean action of 3 policies, each imitation")
    assert describe_policy(load_shipped_policy("phantom1")) == describe_folder(SHIPPED_POLICIES["phantom1"])


def test_a_warm_start_then_ppo_and_a_fine_tune_are_told_apart():
    meta = {"timesteps": 5000, "config": {"bc": {"episodes": 10, "dagger_rounds": 0}, "init_from": "general"}}
    assert describe_run(meta) == "imitation of the privileged controller (behaviour cloning on 10 demonstrations) + 5000 PPO steps, fine-tuned from general"
    with pytest.raises(ValueError, match="integer 'timesteps'"):
        describe_run({"config": {}})


def test_a_folder_without_run_metadata_is_named(tmp_path):
    with pytest.raises(ValueError, match=f"policy {tmp_path}: cannot read run.json"):
        describe_folder(tmp_path)
