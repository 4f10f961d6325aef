"""A training run's folder on disk, written so that a run killed at any point loses nothing.

* A checkpoint is written whole into ``checkpoints/step_N.partial/`` and renamed to
  ``checkpoints/step_N/``; then the ``checkpoints/latest`` marker is replaced by a rename.
  A kill leaves either the previous checkpoint and marker, or the new ones, plus at most a
  ``.partial`` folder that the next resume removes.
* :func:`latest_checkpoint` reads the marker and checks the checkpoint it names; an empty,
  stale or corrupt one is fallen back from, with a warning, to the newest checkpoint that
  is whole.
* The logs (``progress.csv``, ``curves.csv``, ``wall_time.csv``) are appended across
  resumes: :func:`trim_log` drops the rows past the checkpoint a run resumes from (and a
  row a kill cut short), so every update and episode appears once.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import warnings
import zipfile
from pathlib import Path

from sonobot.agents.config import RUN_FORMAT, TrainConfig, config_dict
from sonobot.agents.pipelines import needs_sr, needs_us

PARTIAL = ".partial"
"""Suffix of a checkpoint folder being written."""


def wall_seconds(run_dir: Path) -> float | None:
    """A run's training wall time: the sum of its segments in wall_time.csv (steps, seconds per line), None without one."""
    path = Path(run_dir) / "wall_time.csv"
    return sum(float(line.split(",")[1]) for line in path.read_text().split()) if path.exists() else None


def run_folder(run_dirs: str | Path, name: str, seed: int) -> Path:
    """The folder of a study's run of `seed` (``sonobot experiment ppo-runs``): ``RUN_DIRS/{name}_s{seed}``."""
    return Path(run_dirs) / f"{name}_s{seed}"


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write `text` to `path` whole or not at all (a temporary file beside it, then a rename)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def checkpoint_steps(path: Path) -> int | None:
    """N of a checkpoint folder ``step_N`` (None for any other name)."""
    digits = path.name.removeprefix("step_")
    return int(digits) if path.name.startswith("step_") and digits.isdigit() else None


def checkpoint_problem(path: Path, needs_sr: bool) -> str | None:
    """What is wrong with the checkpoint folder `path` (None: it is whole): its run.json reads
    and names its steps, model.zip is a whole zip, vecnormalize.pkl and (`needs_sr`) sr.pt are there."""
    if not path.is_dir():
        return f"{path} is not a folder"
    try:
        meta = json.loads((path / "run.json").read_text())
        if not isinstance(meta, dict) or not isinstance(meta.get("timesteps"), int):
            return f"{path / 'run.json'} names no timesteps"
        pipeline = (meta.get("config") or {}).get("pipeline") if isinstance(meta.get("config"), dict) else None
    except (OSError, ValueError) as exc:
        return f"{path / 'run.json'} cannot be read: {exc}"
    try:
        with zipfile.ZipFile(path / "model.zip") as z:
            bad = z.testzip()
        if bad is not None:
            return f"{path / 'model.zip'} is corrupt ({bad})"
    except (OSError, zipfile.BadZipFile) as exc:
        return f"{path / 'model.zip'} is not a whole zip: {exc}"
    for name in ("vecnormalize.pkl",) + (("sr.pt",) if needs_sr else ()) + (("us.pt",) if needs_us(pipeline) else ()):
        if not (path / name).is_file() or (path / name).stat().st_size == 0:
            return f"{path / name} is missing or empty"
    return None


def latest_checkpoint(run_dir: Path, needs_sr: bool = False, warn: bool = True) -> Path | None:
    """The newest whole checkpoint of a run, or None if it has none: the one the
    ``latest`` marker names, or (the marker missing, empty, stale or naming a corrupt
    checkpoint) the newest whole ``step_N`` folder, with a warning saying why."""
    folder = Path(run_dir) / "checkpoints"
    marker = folder / "latest"
    why = None
    if marker.exists():
        try:
            name = marker.read_text().strip()
        except OSError as exc:
            name, why = "", f"the marker {marker} cannot be read ({exc})"
        if name:
            path = folder / name
            why = checkpoint_problem(path, needs_sr) if checkpoint_steps(path) is not None else f"the marker names {name!r}"
            if why is None:
                return path
        elif why is None:
            why = f"the marker {marker} is empty"
    candidates = sorted((p for p in folder.glob("step_*") if checkpoint_steps(p) is not None), key=checkpoint_steps, reverse=True)
    for path in candidates:
        if checkpoint_problem(path, needs_sr) is None:
            if warn and why:
                warnings.warn(f"{why}: resuming from {path.name}, the newest whole checkpoint", stacklevel=2)
            return path
    if warn and why:
        warnings.warn(f"{why}, and no other checkpoint in {folder} is whole", stacklevel=2)
    return None


def write_checkpoint(run_dir: Path, steps: int, write) -> Path:
    """Write checkpoint ``step_<steps>`` of `run_dir` whole: `write(folder)` fills a
    ``.partial`` folder, renamed into place (replacing an older one of the same name), then
    the ``latest`` marker is replaced."""
    folder = Path(run_dir) / "checkpoints"
    final = write_folder(folder / f"step_{steps}", write)  # it exists: the final save of a run that ends on a checkpoint's step
    atomic_write_text(folder / "latest", final.name)
    return final


def write_folder(final: Path, write) -> Path:
    """Write the folder `final` whole: `write(tmp)` fills ``final.partial`` beside it, which then
    replaces `final`; a kill leaves the old folder at `final` (or at ``final.old``), or the new one."""
    tmp = final.with_name(final.name + PARTIAL)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    write(tmp)
    if final.exists():
        old = final.with_name(final.name + ".old")
        shutil.rmtree(old, ignore_errors=True)
        os.replace(final, old)
        os.replace(tmp, final)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, final)
    return final


def remove_partial(run_dir: Path) -> None:
    """Remove what a killed checkpoint write left (``.partial`` and ``.old`` folders)."""
    for path in (Path(run_dir) / "checkpoints").glob("step_*"):
        if path.is_dir() and (path.name.endswith(PARTIAL) or path.name.endswith(".old")):
            shutil.rmtree(path, ignore_errors=True)


def trim_log(path: Path, key: str | int, max_timesteps: int) -> int:
    """Keep the rows of the CSV log `path` whose timesteps (column `key`: a header name, or
    an index for a header-less file) are at most `max_timesteps`, each once, and drop any
    row a kill cut short; rewritten whole. Returns the rows kept (0 if there is no file)."""
    if not path.exists():
        return 0
    rows = list(csv.reader(io.StringIO(path.read_text())))
    header = [] if isinstance(key, int) else rows[:1]
    body = rows[len(header):]
    col = key if isinstance(key, int) else (header[0].index(key) if header and key in header[0] else None)
    width = len(header[0]) if header else max((len(r) for r in body), default=0)
    kept, seen = [], set()
    for row in body:
        if col is None or len(row) != width:
            continue
        try:
            t = float(row[col])
        except ValueError:
            continue
        if t <= max_timesteps and tuple(row) not in seen:
            seen.add(tuple(row))
            kept.append(row)
    if not path.read_text().endswith("\n") or kept != body:
        out = io.StringIO()
        csv.writer(out, lineterminator="\n").writerows(header + kept)
        atomic_write_text(path, out.getvalue())
    return len(kept)


def appending_csv_format(path: Path):
    """An SB3 CSV log writer that appends to `path` (after :func:`trim_log`) instead of
    truncating it, as SB3's own does; a new column rewrites the file whole (renamed into place)."""
    from stable_baselines3.common.logger import CSVOutputFormat, KVWriter

    class AppendingCSV(CSVOutputFormat):
        def __init__(self, filename: Path) -> None:  # noqa: D401 - SB3's writer, opened to append
            KVWriter.__init__(self)
            self.path = Path(filename)
            text = self.path.read_text() if self.path.exists() else ""
            self.keys = next(csv.reader(io.StringIO(text)), []) if text else []
            self.separator, self.quotechar = ",", '"'
            self.file = open(self.path, "a+")

        def write(self, key_values, key_excluded, step: int = 0) -> None:
            from stable_baselines3.common.logger import filter_excluded_keys

            extra = filter_excluded_keys(key_values, key_excluded, "csv").keys() - set(self.keys)
            if extra:  # a new column: the whole file again, padded, renamed into place
                self.file.close()
                rows = list(csv.reader(io.StringIO(self.path.read_text())))[1:]
                self.keys.extend(sorted(extra))
                out = io.StringIO()
                writer = csv.writer(out, lineterminator="\n")
                writer.writerow(self.keys)
                writer.writerows(r + [""] * (len(self.keys) - len(r)) for r in rows)
                atomic_write_text(self.path, out.getvalue())
                self.file = open(self.path, "a+")
            super().write(key_values, key_excluded, step)

    return AppendingCSV(path)


INIT_STEPS = "init_steps.json"
"""A run's record of the training its --init-from policy had had (ppo_steps, imitation_steps)."""


def run_steps(meta: dict) -> tuple[int, int | None]:
    """(PPO environment steps, imitation steps) of a checkpoint's run.json: ``ppo_steps`` and
    ``imitation_steps`` where it records them; an older one records ``timesteps`` (its PPO steps)
    only, and its imitation steps are unknown (None)."""
    ppo = meta.get("ppo_steps", meta.get("timesteps"))
    if isinstance(ppo, bool) or not isinstance(ppo, int):
        raise ValueError(f"run metadata names no PPO steps (ppo_steps or timesteps): {meta!r}")
    imitation = meta.get("imitation_steps")
    return ppo, imitation if isinstance(imitation, int) and not isinstance(imitation, bool) else None


WARM_START_KEY = "warm_start"
"""The key under which an exported run.json (``sonobot export``) holds the run.json of the policy its
run was fine-tuned from, when that policy is a folder that does not ship with the export."""


def warm_start_meta(meta: dict) -> dict | None:
    """The run.json of the policy the run of `meta` was fine-tuned from (its ``init_from``: a shipped
    policy's name or a folder, or the copy an export holds under WARM_START_KEY); None for a run that
    started afresh. ValueError naming ``init_from`` where its run.json is not here, since a training
    record would then leave out the warm start's training."""
    if isinstance(meta.get(WARM_START_KEY), dict):
        return meta[WARM_START_KEY]
    init_from = meta["config"].get("init_from")
    if not init_from:
        return None
    from sonobot.agents.policy import SHIPPED_POLICIES

    path = SHIPPED_POLICIES.get(init_from, Path(init_from)) / "run.json"
    if not path.exists():
        raise ValueError(f"the policy was fine-tuned from {init_from}, whose run.json is not here: its training record is incomplete")
    return json.loads(path.read_text())


def write_init_steps(run_dir: Path, init_folder: Path) -> None:
    """Record in `run_dir` the PPO and imitation steps of the policy in `init_folder` that the run starts from."""
    ppo, imitation = run_steps(json.loads((Path(init_folder) / "run.json").read_text()))
    atomic_write_text(Path(run_dir) / INIT_STEPS, json.dumps({"ppo_steps": ppo, "imitation_steps": imitation, "from": str(init_folder)}))


def lineage_steps(run_dir: Path, ppo_steps: int) -> dict:
    """The ``ppo_steps`` and ``imitation_steps`` a checkpoint of `run_dir` records: this run's PPO
    environment steps (`ppo_steps`) and its warm start's (bc.json: the imitation data's env steps,
    demonstrations and DAgger rounds), each plus those of the policy it started from
    (:data:`INIT_STEPS`; imitation None where that policy's are unknown)."""
    run_dir = Path(run_dir)
    bc = run_dir / "bc.json"
    imitation: int | None = int(json.loads(bc.read_text())["samples"]) if bc.exists() else 0
    init = run_dir / INIT_STEPS
    if init.exists():
        before = json.loads(init.read_text())
        ppo_steps += int(before["ppo_steps"])
        imitation = None if before["imitation_steps"] is None else imitation + int(before["imitation_steps"])
    return {"ppo_steps": int(ppo_steps), "imitation_steps": imitation}


def save_checkpoint(model, venv, cfg: TrainConfig, run_dir: Path, wall_s: float = 0.0) -> Path:
    """Write model, normalization and run metadata whole (sonobot.agents.rundir.write_checkpoint),
    then point checkpoints/latest at it; `wall_s`: the run's PPO wall time so far (s, all segments).
    run.json's ``timesteps`` is this run's step counter (where a resume continues); ``ppo_steps``
    and ``imitation_steps`` the policy's whole training (:func:`lineage_steps`)."""

    def write(folder: Path) -> None:
        model.save(folder / "model.zip")
        venv.save(str(folder / "vecnormalize.pkl"))
        if needs_sr(cfg.pipeline):
            shutil.copy2(run_dir / "sr.pt", folder / "sr.pt")
        if needs_us(cfg.pipeline):
            shutil.copy2(run_dir / "us.pt", folder / "us.pt")
        meta = {"format": RUN_FORMAT, "timesteps": model.num_timesteps, **lineage_steps(run_dir, model.num_timesteps), "config": config_dict(cfg),
                "action_low": -1.0, "action_high": 1.0, "train_wall_s": round(float(wall_s), 3)}
        (folder / "run.json").write_text(json.dumps(meta, indent=2))

    return write_checkpoint(run_dir, model.num_timesteps, write)
