"""`sonobot evaluate --out DIR --video K`: the run folder that `sonobot report DIR` reads."""

import csv
import json
import subprocess
import sys
from argparse import Namespace

import pytest

from sonobot.cli import main
from sonobot.viz.record import recording


def sonobot(*args):
    return subprocess.run([sys.executable, "-m", "sonobot.cli", *args], capture_output=True, text=True, timeout=600)


def test_evaluate_records_the_first_k_episodes_and_the_report_reads_its_folder(tmp_path):
    out = tmp_path / "eval"
    proc = sonobot("evaluate", "--episodes", "2", "--video", "1", "--out", str(out), "--set", "env.max_episode_seconds=1")
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["label"] == "policy alone" and summary["episodes"] == 2 and summary["videos"] == ["episode_0.mp4"]
    assert summary["made"].startswith("shipped policy 'us_ppo' (PPO, 204800 steps, fine-tuned from its warm start: imitation")  # how it was made
    with open(out / "episodes.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["video"] for r in rows] == ["episode_0.mp4", ""] and (out / "episode_0.mp4").exists() and not (out / "episode_1.mp4").exists()
    with open(out / "traces.csv") as fh:
        steps = list(csv.DictReader(fh))
    assert {r["episode"] for r in steps} == {"0", "1"} and steps[0]["phase"] == "approach"
    assert main(["report", str(out)]) == 0 and "episode_0.mp4" in (out / "report.html").read_text()


def test_video_without_a_folder_or_below_zero_is_refused():
    with pytest.raises(ValueError, match="give --out DIR too"):
        recording(None, Namespace(video=1, out=None), None, [])
    with pytest.raises(ValueError, match="--video must be a whole number of episodes >= 0, got -1"):
        recording(None, Namespace(video=-1, out="x"), None, [])
    assert recording(None, Namespace(video=0, out=None), None, []) is None
