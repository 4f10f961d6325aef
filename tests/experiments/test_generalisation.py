"""sonobot experiment generalisation: every condition on one episode, the schema of the issue, resumed from its cache."""

import json
import subprocess
import sys
from types import SimpleNamespace

from sonobot.experiments.generalisation import CONDITIONS, KEYS, condition_options, training_record


def sonobot(*args):
    return subprocess.run([sys.executable, "-m", "sonobot.cli", *args], capture_output=True, text=True, timeout=900)


def test_one_episode_per_condition_writes_the_schema_and_resumes(tmp_path):
    out, cache = tmp_path / "g.json", tmp_path / "cache"
    proc = sonobot("experiment", "generalisation", "--policy", "general", "--episodes", "1", "--seed", "1000000",
                   "--json", str(out), "--cache-dir", str(cache))
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads(out.read_text())
    assert set(data["policy"]) >= {"name", "ppo_steps", "imitation_steps"} and data["policy"]["name"] == "general"
    assert data["policy"]["ppo_steps"] == 0 and data["policy"]["imitation_episodes"] == 80 + 20 * 40  # the shipped run.json
    for part in ("conditions", "privileged"):
        assert list(data[part]) == list(CONDITIONS)
        for cell in data[part].values():
            assert set(cell) == set(KEYS) and cell["episodes"] == 1 and 0 <= cell["success_rate"] <= 1
    assert all(c["success_rate"] == 1 for c in data["privileged"].values())  # the task stays solvable
    table = out.with_suffix(".md").read_text()
    assert all(f"| {name} |" in table for name in CONDITIONS)
    again = sonobot("experiment", "generalisation", "--policy", "general", "--episodes", "1", "--seed", "1000000",
                    "--json", str(out), "--cache-dir", str(cache), "--conditions", "stiff", "moving")
    assert again.returncode == 0, again.stderr[-3000:]
    resumed = json.loads(out.read_text())
    assert resumed["episodes_from_cache"] == 4 and resumed["conditions"]["stiff"] == data["conditions"]["stiff"]


def test_bad_settings_are_refused_before_any_episode(tmp_path):
    for args, words in ((("--episodes", "0"), "--episodes must be >= 1"), (("--conditions", "windy"), "windy"),
                        (("--policy", str(tmp_path / "none")), "none")):
        proc = sonobot("experiment", "generalisation", *args, "--json", str(tmp_path / "g.json"), "--cache-dir", str(tmp_path / "c"))
        assert proc.returncode == 2 and words in proc.stderr, proc.stderr[-2000:]
    assert not (tmp_path / "g.json").exists()


def test_conditions_sit_on_the_policys_options_and_the_record_sums_an_ensemble_and_a_fine_tunes_start():
    from sonobot.agents.policy import policy_or_shipped

    base = {"phantom": "any", "stiffness_range": (1.0, 2.0), "randomisation": {"lighting": True}}
    stiff = condition_options(base, "stiff")
    assert stiff["stiffness_range"] is None and stiff["randomisation"] == {"lighting": True, "stiffness_range": [8.0, 12.0]}
    assert condition_options(base, "in_distribution") == base and condition_options(base, "moving")["motion"] == "moving"
    general = training_record(policy_or_shipped("general"))
    assert general["ppo_steps"] == 0 and general["imitation_episodes"] == 80 + 20 * 40
    assert general["imitation_steps"] == 200 * general["imitation_episodes"] and general["imitation_steps_bound"]
    tuned = training_record(policy_or_shipped("us_ppo"))  # PPO from a warm start of general's recipe: that counts too
    assert tuned == dict(general, ppo_steps=204800)
    assert training_record(SimpleNamespace(members=[policy_or_shipped("general")] * 2))["imitation_episodes"] == 2 * 880
