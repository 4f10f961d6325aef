"""Episode recordings of the real system: one HDF5 file per episode, its reader, the replay video.

Format ``sonobot-real-recording`` version 1 (HDF5, readable by h5py, HDFView, MATLAB, ...).
Root attributes: ``format``, ``version``, ``created`` (ISO 8601 UTC), ``meta`` (JSON: the
command, the loop and robot configuration), ``status`` ("running" while written, then
"completed" or "error") and ``error`` (the message, "" if none). Groups, each dataset
growing along axis 0:

* ``cycles`` (one row per control cycle): ``t`` robot clock (s); ``clock`` loop clock (s);
  ``force``, ``torque`` (N, N·m, world frame, probe on environment); ``position`` TCP (m,
  world frame); ``rotation`` TCP rotation vector (rad); ``velocity`` commanded TCP velocity
  (m/s, world frame); ``late`` (bool, the cycle overran its period).
* ``steps`` (one row per agent step): ``t`` (s); ``cycle`` (index into ``cycles``);
  ``action`` (N for F2D, m for D2F, world frame); ``similarity`` (the US frame's MI relative
  to the template, NaN without one).
* ``camera`` / ``us`` (only when a source was given): ``t`` (s) and ``frames`` — uint8 RGB
  (N, H, W, 3) / gray (N, rows, cols).

Rows are written to disk every few seconds (:data:`sonobot.real.loop.FLUSH_EVERY_S`) and the
file is closed in every case, so a run that ends in an error keeps everything up to it. h5py is an optional dependency
(``pip install sonobot[real]``).
"""

from __future__ import annotations

import datetime
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sonobot.real import require

FORMAT = "sonobot-real-recording"
VERSION = 1
CYCLE_FIELDS = {"t": (), "clock": (), "force": (3,), "torque": (3,), "position": (3,), "rotation": (3,), "velocity": (3,), "late": ()}
STEP_FIELDS = {"t": (), "cycle": (), "action": (3,), "similarity": ()}
_DTYPES = {"late": bool, "cycle": np.int64}


def free_path(path: str | Path) -> Path:
    """`path` if no file is there, else the first free ``stem_2.h5``, ``stem_3.h5``, ... beside it
    (a new recording never replaces an old one)."""
    path = Path(path)
    n = 1
    candidate = path
    while candidate.exists():
        n += 1
        candidate = path.with_name(f"{path.stem}_{n}{path.suffix}")
    return candidate


class Recorder:
    """Writes one episode (see the module docstring). Use as a context manager or call :meth:`close`.

    An existing file is refused (ValueError; see :func:`free_path`) unless `overwrite`."""

    def __init__(self, path: str | Path, meta: dict, camera_size: tuple[int, int] | None = None, us_size: tuple[int, int] | None = None,
                 overwrite: bool = False) -> None:
        h5py = require("h5py", "episode recording")
        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise ValueError(f"recording {str(self.path)!r} exists: refusing to replace it (pick another name)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = h5py.File(self.path, "w")
        f = self._f
        f.attrs.update(format=FORMAT, version=VERSION, status="running", error="",
                       created=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"), meta=json.dumps(meta, default=str))
        self._groups = {"cycles": CYCLE_FIELDS, "steps": STEP_FIELDS}
        for name, fields in self._groups.items():
            g = f.create_group(name)
            for key, shape in fields.items():
                g.create_dataset(key, shape=(0, *shape), maxshape=(None, *shape), dtype=_DTYPES.get(key, np.float64), chunks=(256, *shape))
        for name, size, channels in (("camera", camera_size, (3,)), ("us", us_size, ())):
            if size is not None:
                g = f.create_group(name)
                g.create_dataset("t", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(64,))
                shape = (*size, *channels)
                g.create_dataset("frames", shape=(0, *shape), maxshape=(None, *shape), dtype=np.uint8, chunks=(1, *shape))
                self._groups[name] = {"t": (), "frames": shape}
        self._rows: dict[str, list[dict]] = {name: [] for name in self._groups}
        self.closed = False

    def cycle(self, **row) -> None:
        """Buffer one control cycle's row (the keys of CYCLE_FIELDS)."""
        self._rows["cycles"].append(row)

    def step(self, **row) -> None:
        """Buffer one agent step's row (the keys of STEP_FIELDS)."""
        self._rows["steps"].append(row)

    def frame(self, kind: str, t: float, frame: np.ndarray) -> None:
        """Buffer a "camera" or "us" frame taken at robot time `t` (s)."""
        if kind not in self._groups or kind in ("cycles", "steps"):
            raise ValueError(f"this recording has no {kind!r} stream (streams: {sorted(set(self._groups) - {'cycles', 'steps'})})")
        self._rows[kind].append({"t": t, "frames": frame})

    def flush(self) -> None:
        """Append the buffered rows to the file and flush it."""
        for name, rows in self._rows.items():
            if not rows:
                continue
            g = self._f[name]
            for key in self._groups[name]:
                data = np.asarray([r[key] for r in rows])
                ds = g[key]
                n = ds.shape[0]
                ds.resize(n + len(rows), axis=0)
                ds[n:] = data
            rows.clear()
        self._f.flush()

    def close(self, status: str = "completed", error: str = "") -> None:
        """Flush, set the final status ("completed" or "error") and the error message, close (idempotent)."""
        if self.closed:
            return
        try:
            self.flush()
            self._f.attrs.update(status=status, error=error)
        finally:
            self._f.close()
            self.closed = True

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close("error" if exc is not None else "completed", "" if exc is None else f"{type(exc).__name__}: {exc}")


@dataclass
class Recording:
    """A recording read back: root attributes and every stream as numpy arrays."""

    attrs: dict
    """format, version, created, meta (parsed JSON), status, error."""
    cycles: dict[str, np.ndarray]
    """Per control cycle: the CYCLE_FIELDS arrays."""
    steps: dict[str, np.ndarray]
    """Per agent step: the STEP_FIELDS arrays."""
    camera: dict[str, np.ndarray] | None
    """Camera "t" and "frames" (N, H, W, 3), or None."""
    us: dict[str, np.ndarray] | None
    """US "t" and "frames" (N, rows, cols), or None."""


def read_recording(path: str | Path) -> Recording:
    """Read a recording; ValueError naming the file if it is missing or not this format."""
    h5py = require("h5py", "episode recording")
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, FileNotFoundError) as exc:
        raise ValueError(f"recording {str(path)!r} could not be opened as HDF5: {exc}") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"recording {str(path)!r} is not a {FORMAT} file (format attribute {f.attrs.get('format')!r})")
        if int(f.attrs.get("version", -1)) != VERSION:
            raise ValueError(f"recording {str(path)!r} has version {f.attrs.get('version')!r}, this sonobot reads version {VERSION}")
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
        attrs["meta"] = json.loads(attrs.get("meta", "{}"))

        def group(name):
            return {k: f[name][k][()] for k in f[name]} if name in f else None

        return Recording(attrs, group("cycles"), group("steps"), group("camera"), group("us"))


def replay(path: str | Path, out: str | Path, fps: float | None = None, size: int = 128) -> int:
    """Write the recording as a video (``.mp4`` or ``.gif``): camera | US image | normal-force
    trace (with the 20 N limit) side by side, one frame per agent step, at the agent rate
    (or `fps`); panels are `size` pixels high when the recording has no camera. Returns the frame count."""
    from sonobot.env.render import compose_frame
    from sonobot.env.task import SuccessConfig

    rec = read_recording(path)
    steps, cycles = rec.steps, rec.cycles
    if steps["t"].size == 0:
        raise ValueError(f"recording {str(path)!r} holds no agent steps: nothing to replay")
    normal = np.maximum(0.0, -cycles["force"][:, 2])
    band = SuccessConfig()
    side = rec.camera["frames"].shape[1] if rec.camera is not None and rec.camera["t"].size else size
    blank_cam = np.zeros((side, side, 3), np.uint8)
    blank_us = np.zeros((size, size), np.uint8)

    def frame_at(stream, t):
        if stream is None or stream["t"].size == 0:
            return None
        i = int(np.searchsorted(stream["t"], t, side="right")) - 1
        return stream["frames"][max(i, 0)]

    frames = []
    for t, c in zip(steps["t"], steps["cycle"]):
        cam = frame_at(rec.camera, t)
        cam = blank_cam if cam is None else cam
        us = frame_at(rec.us, t)
        frames.append(compose_frame(cam, blank_us if us is None else us, normal[: int(c) + 1], band))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if fps is None:
        dt = np.diff(steps["t"])
        fps = float(1.0 / np.median(dt)) if dt.size and np.median(dt) > 0 else 10.0
    import imageio.v2 as imageio

    if out.suffix.lower() == ".gif":
        imageio.mimsave(out, frames, duration=1.0 / fps, loop=0)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=1)
    return len(frames)

