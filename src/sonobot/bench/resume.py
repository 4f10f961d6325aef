"""``sonobot bench resume``: SIGKILL a tiny training again and again, resume it each time, and
check that nothing is lost (issue 49).

A tiny ``sonobot train`` run (pipeline p1, one env, 64 px, 32-step rollouts, a checkpoint
every 32 steps, 1 s episodes) is started, killed with SIGKILL at a random point (once 1-11
more episodes than at its start are in curves.csv, plus 0-1 s), and resumed with
``--resume``, `--kills` times; then it runs to its budget. Every fourth kill (the 2nd, 6th,
...) lands inside a checkpoint write instead (the training process cuts the checkpoint's
model.zip in half, as a kill while it is written would, and kills itself before the folder
is renamed into place). Before each resume the bench records the log rows on disk and the checkpoint the
resume will start from. Then it checks:

* ``lost_rows``: rows of progress.csv or curves.csv that were on disk at a kill, at or before
  the checkpoint resumed from, and are missing from the final logs (target 0);
* ``duplicated_rows``: repeated timesteps in the final progress.csv and curves.csv (one env:
  one episode per timestep at most; target 0);
* ``final_loads``: the final checkpoint loads as a policy and holds the whole budget;
* ``copy_resumes_in_place``: a copy of the run taken after the first kill, resumed with
  ``--run-dir COPY``, writes only into the copy (the original's files are unchanged);
* ``same_as_uninterrupted``: whether the final weights equal those of an uninterrupted run
  with the same seed (they do not: see docs/design.md, "Resume").

The kill points come from ``numpy.random.default_rng(seed)``.
"""

from __future__ import annotations

import csv
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sonobot.utils.timing import check_writable, machine, write_json

TINY = ["--pipeline", "p1", "--envs", "1", "--n-steps", "32", "--batch-size", "32", "--checkpoint-every", "32", "--image-size", "64",
        "--max-episode-seconds", "1", "--seed", "0"]
"""The tiny run's options (besides --run-dir, --steps and --resume)."""

KILL_IN_CHECKPOINT = """
import os, signal, sys
from sonobot.agents import rundir
from sonobot.cli import main
write = rundir.write_checkpoint
def dying_write(run_dir, steps, fill):
    def fill_then_die(folder):
        fill(folder)
        if steps > 0:  # as if killed halfway through model.zip: the file cut in half, the folder not yet renamed
            model = folder / "model.zip"
            model.write_bytes(model.read_bytes()[: model.stat().st_size // 2])
            os.kill(os.getpid(), signal.SIGKILL)
    return write(run_dir, steps, fill_then_die)
rundir.write_checkpoint = dying_write
sys.exit(main(sys.argv[1:]))
"""
"""Driver of a training process that kills itself inside its next checkpoint write."""


def _command(run_dir: Path, steps: int, resume: bool, die_in_checkpoint: bool) -> list[str]:
    head = [sys.executable, "-c", KILL_IN_CHECKPOINT] if die_in_checkpoint else [sys.executable, "-m", "sonobot.cli"]
    return [*head, "train", *TINY, "--run-dir", str(run_dir), "--steps", str(steps), *(["--resume"] if resume else [])]


def _rows(path: Path, key: str) -> list[tuple]:
    """The complete rows of a CSV log (as tuples), with their timesteps column first."""
    if not path.exists():
        return []
    rows = list(csv.reader(path.open()))
    if not rows or key not in rows[0]:
        return []
    col, width = rows[0].index(key), len(rows[0])
    out = []
    for r in rows[1:]:
        try:
            out.append((float(r[col]), *r) if len(r) == width else None)
        except ValueError:
            continue
    return [r for r in out if r is not None]


def _digest(folder: Path) -> str:
    h = hashlib.sha1()
    for f in sorted(folder.rglob("*")):
        if f.is_file():
            h.update(str(f.relative_to(folder)).encode() + f.read_bytes())
    return h.hexdigest()


LOGS = (("progress.csv", "time/total_timesteps"), ("curves.csv", "timesteps"))


def _train(cmd: list[str], env: dict, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)


def kill_and_resume(work: Path, kills: int, steps: int, seed: int, timeout: float = 600.0, compare: bool = True) -> dict:
    """Run the kill/resume loop in `work` (see the module doc); returns the figures. `compare`:
    also train an uninterrupted run and compare the final weights (else ``same_as_uninterrupted`` is None)."""
    from sonobot.agents.policy import TrainedPolicy
    from sonobot.agents.train import can_resume, latest_checkpoint

    rng = np.random.default_rng(seed)
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    run, copy = work / "run", work / "copy"
    on_disk: dict[str, set] = {name: set() for name, _ in LOGS}
    kill_log = []
    for k in range(kills):
        in_checkpoint = k % 4 == 1
        resume = can_resume(run)
        proc = subprocess.Popen(_command(run, steps, resume, in_checkpoint), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        # a random point of the training: past a random episode count of this segment, plus up to a second
        start_rows = len(_rows(run / "curves.csv", "timesteps"))
        target, extra = start_rows + int(rng.integers(1, 12)), float(rng.uniform(0.0, 1.0))
        finished, deadline = False, time.monotonic() + timeout
        while not in_checkpoint and proc.poll() is None and time.monotonic() < deadline:
            if len(_rows(run / "curves.csv", "timesteps")) >= target:
                time.sleep(extra)
                break
            time.sleep(0.05)
        if in_checkpoint:
            proc.wait(timeout=timeout)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
        else:
            finished = proc.returncode == 0
        stderr = proc.stderr.read().decode(errors="replace")
        proc.stderr.close()
        if proc.returncode not in (0, -signal.SIGKILL):
            raise RuntimeError(f"training run {k} failed (exit {proc.returncode}): {stderr[-2000:]}")
        ckpt = latest_checkpoint(run, warn=False)
        resumed_from = int(ckpt.name.removeprefix("step_")) if ckpt else -1
        for name, key in LOGS:  # the rows a resume must keep: on disk now, at or before its checkpoint
            on_disk[name] |= {r for r in _rows(run / name, key) if r[0] <= resumed_from}
        kill_log.append({"kill": k, "in_checkpoint_write": in_checkpoint, "after_episodes": None if in_checkpoint else target - start_rows,
                         "finished_before_kill": finished, "checkpoint": resumed_from})
        if k == 0 and ckpt is not None:
            shutil.copytree(run, copy)
    original = _digest(run) if copy.exists() else None
    copy_ok = None
    if copy.exists():
        proc = _train(_command(copy, steps, True, False), env, timeout)
        copy_ok = proc.returncode == 0 and _digest(run) == original and latest_checkpoint(copy, warn=False).name == f"step_{steps}"
    proc = _train(_command(run, steps, can_resume(run), False), env, timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"the final resume failed: {proc.stderr[-2000:]}")
    lost, duplicated = 0, 0
    for name, key in LOGS:
        final = _rows(run / name, key)
        times = [r[0] for r in final]
        duplicated += len(times) - len(set(times))
        lost += len(on_disk[name] - set(final))
    final_ckpt = latest_checkpoint(run, warn=False)
    policy = TrainedPolicy(final_ckpt)
    reference = work / "reference"
    proc = _train(_command(reference, steps, False, False), env, timeout) if compare else None
    same = None
    if proc is not None and proc.returncode == 0:
        import torch

        ours = policy.model.policy.state_dict()
        theirs = TrainedPolicy(latest_checkpoint(reference, warn=False)).model.policy.state_dict()
        same = all(torch.equal(ours[k], theirs[k]) for k in ours)
    walls = [float(line.split(",")[1]) for line in (run / "wall_time.csv").read_text().split()]
    return {"kills": kills, "kills_in_checkpoint_write": sum(k["in_checkpoint_write"] for k in kill_log),
            "resumes": len(kill_log), "steps": steps, "seed": seed, "lost_rows": lost, "duplicated_rows": duplicated,
            "rows_checked": {name: len(on_disk[name]) for name, _ in LOGS},
            "final_checkpoint": final_ckpt.name, "final_loads": final_ckpt.name == f"step_{steps}",
            "copy_resumes_in_place": copy_ok, "same_as_uninterrupted": same,
            "wall_time_rows": len(walls), "train_wall_s": round(sum(walls), 1), "kill_log": kill_log}


def add_arguments(parser) -> None:
    parser.add_argument("--kills", type=int, default=20, help="SIGKILLs of the tiny run (default 20)")
    parser.add_argument("--steps", type=int, default=960, help="the tiny run's budget (steps; default 960: 30 checkpoints)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill times (default 0)")
    parser.add_argument("--work-dir", default=None, help="folder for the runs (default: a temporary one, removed after)")
    parser.add_argument("--json", metavar="FILE", default=None, help="write the figures to FILE as JSON")


def run(args) -> int:
    if args.kills < 1 or args.steps < 64:
        raise ValueError(f"--kills must be >= 1 and --steps >= 64, got {args.kills} and {args.steps}")
    check_writable(args.json, "--json")
    work = Path(args.work_dir) if args.work_dir else Path(tempfile.mkdtemp(prefix="sonobot_resume_"))
    if args.work_dir and work.exists() and any(work.iterdir()):
        raise ValueError(f"--work-dir {work} is not empty")
    t0 = time.perf_counter()
    try:
        res = kill_and_resume(work, int(args.kills), int(args.steps), int(args.seed))
    finally:
        if not args.work_dir:
            shutil.rmtree(work, ignore_errors=True)
    res["wall_s"] = round(time.perf_counter() - t0, 1)
    print(f"{res['kills']} SIGKILLs ({res['kills_in_checkpoint_write']} inside a checkpoint write): lost rows {res['lost_rows']}, "
          f"duplicated rows {res['duplicated_rows']} (of {sum(res['rows_checked'].values())} checked), final checkpoint "
          f"{res['final_checkpoint']} loads: {res['final_loads']}, a copy resumes in its own folder: {res['copy_resumes_in_place']}, "
          f"same weights as an uninterrupted run: {res['same_as_uninterrupted']}")
    write_json(args.json, {"bench": "resume", **res, "machine": machine()})
    ok = res["lost_rows"] == 0 and res["duplicated_rows"] == 0 and res["final_loads"] and res["copy_resumes_in_place"] is not False
    return 0 if ok else 1
