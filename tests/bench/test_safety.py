"""``sonobot bench safety``: random actions, the force limit's figures, refused options."""

import json

import numpy as np
import pytest

from sonobot.bench import safety
from sonobot.cli import main


def test_random_actions_press_or_spread_uniformly():
    rng = np.random.default_rng(0)
    pressing = np.array([safety.random_action("pressing", rng) for _ in range(500)])
    uniform = np.array([safety.random_action("uniform", rng) for _ in range(500)])
    assert (pressing[:, 2] <= 0).all() and (np.abs(pressing) <= 15).all()
    assert (uniform[:, 2] > 0).any() and (uniform[:, 2] < 0).any() and (np.abs(uniform) <= 15).all()
    with pytest.raises(ValueError, match="action kind"):
        safety.random_action("sideways", rng)


def test_excursions_count_cycles_above_the_limit_across_steps():
    exc = safety._Excursions(20.0)
    exc.feed([10, 21, 25])
    exc.feed([22, 19, 30, 5])
    assert exc.lengths == [3, 1] and exc.run == 0


def test_bench_safety_writes_its_figures(tmp_path, capsys):
    out = tmp_path / "safety.json"
    assert main(["bench", "safety", "--episodes", "2", "--cases", "pressing", "--episode-seconds", "3", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    case = data["cases"]["pressing"]
    assert data["force_limit_n"] == 20.0 and data["env_options"]["image_size"] == 16
    assert case["episodes"] == 2 and case["steps"] > 0 and case["exceptions"] == 0 and case["non_finite"] == 0
    assert case["unflagged"] == 0 and case["flagged"] == case["steps_over_limit"]
    assert case["peak_force_n"] >= case["episode_peak_p50_n"] >= 0
    assert "pressing" in capsys.readouterr().out


def test_bad_bench_options_are_refused(tmp_path):
    assert main(["bench", "safety", "--episodes", "0"]) == 2
    assert main(["bench", "safety", "--episodes", "1", "--image-size", "7", "--json", str(tmp_path / "s.json")]) == 2
    assert not (tmp_path / "s.json").exists()


def test_random_pressing_on_the_table_stays_near_the_limit():
    """Seed 158 of the pressing case slides the probe on the table top; with Bullet's rigid
    table contact its force jumped to 32.4 N in one control cycle (0.6 N the cycle before)."""
    from sonobot.env.scan_env import UltrasoundScanEnv

    env = UltrasoundScanEnv(image_size=16, max_episode_seconds=10.0)
    stats = safety.new_stats()
    safety.run_episode(env, "pressing", 158, stats)
    env.close()
    assert stats["episode_peaks"][0] <= 22.0 and stats["unflagged"] == 0
