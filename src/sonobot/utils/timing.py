"""Benchmark helpers: medians of repeated timings, machine description, JSON output."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Callable


def median_seconds(fn: Callable[[], object], repeats: int = 7, number: int = 1, warmup: int = 1) -> float:
    """Median over `repeats` runs of the mean time (s) of `number` calls of `fn`."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


PACKAGES = ("numpy", "scipy", "pybullet", "torch", "gymnasium", "stable-baselines3")
"""The packages whose versions :func:`machine` records: the ones a simulated trajectory depends on."""
CPU_FLAGS = ("avx2", "avx512f", "fma")
"""CPU features that choose OpenBLAS's kernels (and so the last bits of its products)."""


def machine() -> dict:
    """What the figures were measured on: the CPU (model and the features that choose the
    kernels), core count, Python, platform, the versions of :data:`PACKAGES` and the kernel
    settings of :mod:`sonobot.utils.kernels`.

    Another CPU or another build of numpy or torch may round a product differently in its last
    bit, and a contact-rich episode can then part from the recorded one (docs/results.md,
    "Seeded episodes on another CPU").
    """
    from importlib import metadata

    from sonobot.utils.kernels import cpu_info, kernel_settings

    cpu, flags = cpu_info()
    cpu = cpu or platform.processor() or platform.machine()
    packages = {}
    for name in PACKAGES:
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            packages[name] = None
    return {"cpu": cpu, "cpu_flags": [f for f in CPU_FLAGS if f in flags], "cores": os.cpu_count(),
            "python": platform.python_version(), "platform": platform.platform(), "packages": packages,
            "kernels": kernel_settings()}


def write_json(path: str | Path | None, data: dict) -> None:
    """Write `data` as indented JSON to `path` (parent folders created); no-op if None. The file appears whole or not
    at all (written beside it, then renamed): a run stopped mid-write leaves no corrupt cache or result."""
    if path is None:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2) + "\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def check_writable(path: str | Path | None, option: str) -> None:
    """ValueError naming `option` unless `path` (None: nothing to check) can be written: not a
    folder, an existing file writable, else its nearest existing parent a writable folder
    (the folders between are created when it is written). Writes nothing: commands call it
    before their first episode, so that a bad output path costs no work and loses no results."""
    if path is None:
        return
    if not str(path).strip():
        raise ValueError(f"{option}: an empty path")
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{option} {path} is a folder, not a file")
    if path.exists():
        try:
            open(path, "a").close()  # opened to append, nothing written: its content and times stay
        except OSError as exc:
            raise ValueError(f"{option} {path}: the file is not writable ({exc.strerror})") from None
        return
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{option} {path}: {parent} is a file, not a folder")
    _probe_folder(parent, f"{option} {path}")


def check_writable_folder(path: str | Path | None, option: str) -> None:
    """ValueError naming `option` unless the folder `path` (None: nothing to check) exists as a
    writable folder or can be created (its nearest existing parent a writable folder). Writes nothing."""
    if path is not None and str(path).strip() and Path(path).exists():
        if not Path(path).is_dir():
            raise ValueError(f"{option} {path} is a file, not a folder")
        _probe_folder(Path(path), f"{option} {path}")
        return
    check_writable(path, option)  # None, empty, or a folder to create: the same test as for a new file


def _probe_folder(folder: Path, what: str) -> None:
    """ValueError starting with `what` unless a file can be created in `folder` (a probe file,
    removed at once: permission bits do not tell for root or a read-only file system)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".sonobot_probe_"):
            pass
    except OSError as exc:
        raise ValueError(f"{what}: cannot write in the folder {folder} ({exc.strerror})") from None


def write_csv(path: str | Path, rows: list[dict], fields: list[str] | tuple[str, ...] | None = None) -> None:
    """Write `rows` as CSV to `path` (parent folders created); columns `fields` (default: the
    keys of the first row), keys outside them ignored."""
    import csv

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(fields or rows[0]), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def add_bench_arguments(parser, default_repeats: int = 7) -> None:
    """The options every benchmark takes."""
    parser.add_argument("--json", metavar="FILE", default=None, help="write the figures to FILE as JSON")
    parser.add_argument("--repeats", type=int, default=default_repeats, help="timed repeats (median reported)")
