"""``sonobot bench train``: PPO and env-only rates of one config on a tiny budget, and its JSON."""

import json
import subprocess
import sys

import pytest


def test_bench_train_writes_both_rates_for_both_layouts(tmp_path, sr_checkpoint):
    """Four envs: all in this process, then two workers of two, each encoding its pair's frames in one batch."""
    out = tmp_path / "bench_train.json"
    cmd = [sys.executable, "-m", "sonobot.cli", "bench", "train", "--json", str(out), "--envs", "4", "--steps", "8", "--n-steps", "2",
           "--image-size", "64", "--sr", str(sr_checkpoint), "--repeats", "1"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=600)
    res = json.loads(out.read_text())
    for key in ("env_only_steps_per_s", "ppo_steps_per_s", "ppo_over_env_only"):
        assert set(res[key]) == {"1proc", "2proc"} and all(v > 0 for v in res[key].values())
    for layout in ("1proc", "2proc"):
        assert res["ppo_over_env_only"][layout] == pytest.approx(res["ppo_steps_per_s"][layout] / res["env_only_steps_per_s"][layout], rel=0.01)
    assert set(res["scaling_2proc"]) == {"env_only", "ppo"} and res["envs_per_worker"] == {"1proc": 4, "2proc": 2}
    assert len(res["load_average"]) == 2 and res["machine"]["cores"] >= 1


def test_bench_train_refuses_an_odd_number_of_envs(tmp_path):
    from sonobot.bench import train as bench

    parser = __import__("argparse").ArgumentParser()
    bench.add_arguments(parser)
    with pytest.raises(ValueError, match="--envs must be an even number"):
        bench.run(parser.parse_args(["--envs", "3"]))
