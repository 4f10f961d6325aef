"""sonobot experiment engines: SB3 and RLlib on the same env, seeds and settings, and whether they agree."""

import json

import pytest

from sonobot.cli import main
from sonobot.experiments.engines import overlap

pytest.importorskip("ray")


def test_ranges_over_seeds_overlap_or_not():
    assert overlap([1.0, 3.0], [2.5, 9.0]) and overlap([1.0], [1.0]) and overlap([0.0, 2.0], [0.5])
    assert not overlap([1.0, 2.0], [2.5, 3.0]) and not overlap([], [1.0])


@pytest.mark.expensive
def test_a_tiny_comparison_trains_both_engines_writes_the_verdict_and_resumes(tmp_path):
    out = tmp_path / "engines.json"
    assert main(["experiment", "engines", "--seeds", "0", "--steps", "64", "--envs", "1", "--env-runners", "1", "--checkpoint-every", "64",
                 "--final-episodes", "1", "--curve-bins", "2", "--sets", "ppo.n_steps=32", "ppo.batch_size=32",
                 "env_options.max_episode_seconds=2.0", "--run-dirs", str(tmp_path / "runs"), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["sb3"]["engine"] == "sb3" and data["rllib"]["engine"] == "rllib"
    assert (tmp_path / "runs" / "rllib_s0" / "rllib.json").exists() and (tmp_path / "runs" / "sb3_s0" / "curves.csv").exists()
    assert data["rllib"]["runs"][0]["ppo_steps"] >= 64 and isinstance(data["agree"]["within_spread"], bool)
    assert out.with_suffix(".png").stat().st_size > 0
    # a longer budget resumes both engines' runs where they stopped
    assert main(["experiment", "engines", "--seeds", "0", "--steps", "128", "--envs", "1", "--env-runners", "1", "--checkpoint-every", "64",
                 "--final-episodes", "1", "--curve-bins", "2", "--sets", "ppo.n_steps=32", "ppo.batch_size=32",
                 "env_options.max_episode_seconds=2.0", "--run-dirs", str(tmp_path / "runs"), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["sb3"]["runs"][0]["ppo_steps"] >= 128 and data["rllib"]["runs"][0]["ppo_steps"] >= 128
    steps = [int(r.split(",")[0]) for r in (tmp_path / "runs" / "rllib_s0" / "progress.csv").read_text().splitlines()[1:]]
    assert steps == sorted(set(steps))
