"""`sonobot train --resume` (in process, a tiny p1 run): only the --run-dir given is read and
written, changed options are applied where sound and refused by name otherwise, the logs
append each row once and the wall time sums the segments."""

from __future__ import annotations

import csv
import hashlib
import json
import shutil

from sonobot.cli import main

TINY = ["train", "--pipeline", "p1", "--n-steps", "32", "--batch-size", "32", "--checkpoint-every", "32", "--image-size", "64",
        "--max-episode-seconds", "1", "--envs", "1"]


def digest(folder) -> str:
    h = hashlib.sha1()
    for f in sorted(folder.rglob("*")):
        if f.is_file():
            h.update(str(f.relative_to(folder)).encode() + f.read_bytes())
    return h.hexdigest()


def test_a_copied_run_resumes_in_its_own_folder_with_changed_options_checked(tmp_path, capsys):
    run, copy = tmp_path / "run", tmp_path / "copy"
    assert main([*TINY, "--run-dir", str(run), "--steps", "32", "--seed", "3"]) == 0
    shutil.copytree(run, copy)
    before = digest(run)
    capsys.readouterr()
    # an option that would change the run: refused, naming it, nothing written
    assert main([*TINY, "--run-dir", str(copy), "--steps", "64", "--resume", "--seed", "4", "--motion", "moving"]) == 2
    err = capsys.readouterr().err
    assert "--seed 4 would change the run's seed" in err and "--motion 'moving' would change the run's env_options" in err
    assert (copy / "checkpoints" / "latest").read_text() == "step_32"
    # the same options, or --envs / --checkpoint-every: applied; only the copy is written
    assert main([*TINY, "--run-dir", str(copy), "--steps", "64", "--resume", "--seed", "3", "--checkpoint-every", "64"]) == 0
    assert digest(run) == before
    config = json.loads((copy / "config.json").read_text())
    assert config["run_dir"] == str(copy) and config["checkpoint_every"] == 64 and config["seed"] == 3
    assert (copy / "checkpoints" / "latest").read_text() == "step_64"
    steps = [int(r["time/total_timesteps"]) for r in csv.DictReader((copy / "progress.csv").open())]
    assert steps == [32, 64]  # the first segment's row kept, each update once
    curves = [int(r["timesteps"]) for r in csv.DictReader((copy / "curves.csv").open())]
    assert curves == sorted(set(curves)) and curves[0] == 10
    walls = [float(line.split(",")[1]) for line in (copy / "wall_time.csv").read_text().split()]
    final = json.loads((copy / "checkpoints" / "step_64" / "run.json").read_text())
    assert len(walls) == 2 and abs(sum(walls) - final["train_wall_s"]) < 0.2
