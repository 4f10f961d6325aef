"""The on-disk format of an SR dataset, and loading it into memory.

A dataset is a folder::

    manifest.json         format, version, the CollectConfig, one entry per finished chunk
    chunk_00000.npz       episodes 0 .. k-1 (compressed numpy arrays, below)
    chunk_00001.npz       ...

Each episode of T transitions stores its T + 1 camera frames once; transition t pairs frame
t (I_t) with frame t + 1 (I_{t+1}), so no image is stored twice. Arrays of a chunk file:

==================  ==============  ====================================================
name                shape / dtype   meaning
==================  ==============  ====================================================
frames              (F, H, W, 3) u1 RGB camera images, HWC, as the env emits them
frame_episode       (F,) int64      episode id of the frame
frame_step          (F,) int32      agent step of the frame (0 = the reset frame)
force               (F, 3) f4       measured contact force (N, world frame) at the frame
normal_force        (F,) f4         normal (pressing) force (N, >= 0) at the frame
in_contact          (F,) bool       probe touches the phantom (as the F/T sensor reads it)
us_coupled          (F,) bool       a US image exists (acoustic coupling)
us_similarity       (F,) f4         relative MI of the US image with the env's test-time
                                    template (info["us_similarity"])
probe_offset        (F, 3) f4       probe position minus the true target position (m, world
                                    frame; info["privileged"], a training-time target);
                                    NaN if the env gave no positions or the chunk predates
                                    the key (read as NaN then)
yaw_feature         (F, 3) f4       the phantom's yaw ψ as (sin kψ, cos kψ, k), k its order of
                                    symmetry about z (2 for the boxes; info["privileged"]);
                                    (0, 0, 0) where every
                                    yaw looks the same (the dome: nothing to see); NaN if the
                                    env gave no phantom pose or the chunk predates the key
t_frame             (N,) int64      index (in this chunk) of I_t; I_{t+1} is t_frame + 1
action              (N, 3) f4       action taken at t (env units: desired force, N)
reward              (N,) f4         reward R_t of the step t -> t+1
reward_safety       (N,) f4         its safety-penalty term (<= 0; info["privileged"]
                                    ["reward_terms"]["safety"], 0 if the env reports none)
terminated          (N,) bool       the step ended the episode (safety stop or success)
episode_id          (E,) int64      ids of the chunk's episodes, in order
episode_policy      (E,) str        behaviour policy kind of each episode
==================  ==============  ====================================================

Files are written to a temporary name and renamed, so a chunk file either exists whole or
not at all; the manifest is rewritten the same way after every chunk.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

DATASET_FORMAT = "sonobot-sr-dataset"
DATASET_VERSION = 1
MANIFEST = "manifest.json"

FRAME_KEYS: tuple[str, ...] = ("frames", "frame_episode", "frame_step", "force", "normal_force", "in_contact", "us_coupled", "us_similarity",
                               "probe_offset", "yaw_feature")
TRANSITION_KEYS: tuple[str, ...] = ("t_frame", "action", "reward", "reward_safety", "terminated")
EPISODE_KEYS: tuple[str, ...] = ("episode_id", "episode_policy")
CHUNK_KEYS: tuple[str, ...] = FRAME_KEYS + TRANSITION_KEYS + EPISODE_KEYS

INFO_KEYS: tuple[str, ...] = ("contact_force", "normal_force", "in_contact", "us_coupled", "us_similarity")
"""Keys every env ``info`` must carry at its top level for collection."""

OFFSET_INFO_KEYS: tuple[str, str] = ("probe_position", "target_position")
"""Info keys of the probe-target offset a frame records when the env gives both (NaN otherwise):
the probe's at the top level, the target's under ``info["privileged"]``."""

ADDED_KEYS: dict[str, int] = {"probe_offset": 3, "yaw_feature": 3}
"""Frame keys added after the first datasets were collected, with their widths: a chunk
without them reads as NaN there (so older data still loads; what needs them checks for NaN)."""

US_STATE_NAMES: tuple[str, ...] = ("us_coupled", "us_similarity")
"""The US state the linear probe recovers (with the three force components)."""


def chunk_name(chunk: int) -> str:
    """File name of chunk number `chunk`."""
    return f"chunk_{chunk:05d}.npz"


def yaw_feature(phantom_pose, order: int | None) -> np.ndarray:
    """(3,) f4: (sin kψ, cos kψ, k) of the pose's yaw ψ for a phantom of symmetry order k
    (equal for every yaw that looks the same); (0, 0, 0) for k = 0; NaN if either is unknown."""
    if phantom_pose is None or order is None:
        return np.full(3, np.nan, dtype=np.float32)
    if order == 0:
        return np.zeros(3, dtype=np.float32)
    yaw = float(np.asarray(phantom_pose, dtype=np.float64).reshape(3)[2])
    return np.array([math.sin(order * yaw), math.cos(order * yaw), order], dtype=np.float32)


class EpisodeRecorder:
    """Accumulates one episode: call :meth:`start` after reset, :meth:`step` after each step."""

    def __init__(self, episode_id: int, policy_kind: str, yaw_order: int | None = None) -> None:
        self.episode_id = int(episode_id)
        self.policy_kind = str(policy_kind)
        self.yaw_order = yaw_order
        """The phantom's order of symmetry about z (0: the dome), None if unknown."""
        self._frames: dict[str, list] = {k: [] for k in FRAME_KEYS}
        self._transitions: dict[str, list] = {k: [] for k in ("action", "reward", "reward_safety", "terminated")}

    def _frame(self, obs: Any, info: dict[str, Any]) -> None:
        missing = [k for k in INFO_KEYS if k not in info]
        if missing:
            raise ValueError(f"env info lacks key(s) {missing} needed for SR data collection")
        image = np.asarray(obs)
        if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
            raise ValueError(f"observation must be a uint8 (H, W, 3) RGB image, got {image.dtype} {image.shape}")
        f = self._frames
        f["frames"].append(image.copy())
        f["frame_episode"].append(self.episode_id)
        f["frame_step"].append(len(f["frame_step"]))
        f["force"].append(np.asarray(info["contact_force"], dtype=np.float32).reshape(3))
        f["normal_force"].append(float(info["normal_force"]))
        f["in_contact"].append(bool(info["in_contact"]))
        f["us_coupled"].append(bool(info["us_coupled"]))
        f["us_similarity"].append(float(info["us_similarity"]))
        privileged = info.get("privileged", {})  # training-time targets: the simulator's state
        probe_key, target_key = OFFSET_INFO_KEYS
        if probe_key in info and target_key in privileged:
            offset = np.asarray(info[probe_key], dtype=np.float64).reshape(3) - np.asarray(privileged[target_key], dtype=np.float64).reshape(3)
        else:
            offset = np.full(3, np.nan)
        f["probe_offset"].append(offset.astype(np.float32))
        f["yaw_feature"].append(yaw_feature(privileged.get("phantom_pose"), self.yaw_order))

    def start(self, obs: Any, info: dict[str, Any]) -> None:
        """Record the reset frame."""
        if self._frames["frames"]:
            raise RuntimeError("EpisodeRecorder.start called twice")
        self._frame(obs, info)

    def step(self, action: Any, reward: float, terminated: bool, obs: Any, info: dict[str, Any]) -> None:
        """Record the transition that led to `obs` and the frame `obs` itself."""
        if not self._frames["frames"]:
            raise RuntimeError("EpisodeRecorder.step called before start")
        self._transitions["action"].append(np.asarray(action, dtype=np.float32).reshape(-1))
        self._transitions["reward"].append(float(reward))
        self._transitions["reward_safety"].append(float(info.get("privileged", {}).get("reward_terms", {}).get("safety", 0.0)))
        self._transitions["terminated"].append(bool(terminated))
        self._frame(obs, info)

    @property
    def n_transitions(self) -> int:
        return len(self._transitions["reward"])

    def arrays(self) -> dict[str, np.ndarray]:
        """The episode as chunk arrays (t_frame relative to the episode's first frame)."""
        f, t = self._frames, self._transitions
        n = self.n_transitions
        return {
            "frames": np.stack(f["frames"]),
            "frame_episode": np.asarray(f["frame_episode"], dtype=np.int64),
            "frame_step": np.asarray(f["frame_step"], dtype=np.int32),
            "force": np.stack(f["force"]).astype(np.float32),
            "normal_force": np.asarray(f["normal_force"], dtype=np.float32),
            "in_contact": np.asarray(f["in_contact"], dtype=bool),
            "us_coupled": np.asarray(f["us_coupled"], dtype=bool),
            "us_similarity": np.asarray(f["us_similarity"], dtype=np.float32),
            "probe_offset": np.stack(f["probe_offset"]).astype(np.float32),
            "yaw_feature": np.stack(f["yaw_feature"]).astype(np.float32),
            "t_frame": np.arange(n, dtype=np.int64),
            "action": np.stack(t["action"]).astype(np.float32) if n else np.zeros((0, 3), np.float32),
            "reward": np.asarray(t["reward"], dtype=np.float32),
            "reward_safety": np.asarray(t["reward_safety"], dtype=np.float32),
            "terminated": np.asarray(t["terminated"], dtype=bool),
            "episode_id": np.asarray([self.episode_id], dtype=np.int64),
            "episode_policy": np.asarray([self.policy_kind], dtype="U32"),
        }


def concat_parts(parts: Sequence[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Concatenate episode or chunk arrays, shifting ``t_frame`` to the joined frame index."""
    if not parts:
        raise ValueError("concat_parts needs at least one part")
    offsets = np.cumsum([0] + [len(p["frames"]) for p in parts[:-1]])
    out = {k: np.concatenate([p[k] for p in parts]) for k in CHUNK_KEYS if k != "t_frame"}
    out["t_frame"] = np.concatenate([p["t_frame"] + off for p, off in zip(parts, offsets)])
    return out


def _atomic_write(path: Path, write: Callable[[Any], None]) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_chunk(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Write chunk arrays to `path` atomically (compressed .npz)."""
    missing = sorted(set(CHUNK_KEYS) - set(arrays))
    if missing:
        raise ValueError(f"chunk arrays lack key(s) {missing}")
    _atomic_write(Path(path), lambda fh: np.savez_compressed(fh, **{k: arrays[k] for k in CHUNK_KEYS}))


def read_chunk(path: str | Path) -> dict[str, np.ndarray]:
    """Load and check one chunk file; ValueError naming the file if it is not a valid chunk."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception as exc:  # zipfile, OSError, pickle refusal, bad header ...
        raise ValueError(f"{path}: not a readable SR dataset chunk ({type(exc).__name__}: {exc})") from exc
    for key, width in ADDED_KEYS.items():  # a chunk collected before the key existed
        if key not in arrays and "frames" in arrays:
            arrays[key] = np.full((len(arrays["frames"]), width), np.nan, dtype=np.float32)
    missing = sorted(set(CHUNK_KEYS) - set(arrays))
    if missing:
        raise ValueError(f"{path}: SR dataset chunk lacks array(s) {missing}")
    n_f, n_t = len(arrays["frames"]), len(arrays["reward"])
    bad = [k for k in FRAME_KEYS if len(arrays[k]) != n_f] + [k for k in TRANSITION_KEYS if len(arrays[k]) != n_t]
    if bad or arrays["frames"].dtype != np.uint8 or arrays["frames"].ndim != 4:
        raise ValueError(f"{path}: inconsistent SR dataset chunk (lengths of {bad or ['frames']} do not match)")
    t = arrays["t_frame"]
    same_episode = arrays["frame_episode"][np.minimum(t + 1, n_f - 1)] == arrays["frame_episode"][np.minimum(t, n_f - 1)]
    if n_t and (t.min() < 0 or t.max() + 1 >= n_f or not same_episode.all()):
        raise ValueError(f"{path}: t_frame points outside its episode's frames")
    return arrays


def write_manifest(folder: str | Path, manifest: dict[str, Any]) -> None:
    """Write ``manifest.json`` atomically."""
    text = json.dumps(manifest, indent=1, sort_keys=True).encode()
    _atomic_write(Path(folder) / MANIFEST, lambda fh: fh.write(text))


def read_manifest(folder: str | Path) -> dict[str, Any]:
    """Read and check a dataset folder's manifest."""
    path = Path(folder) / MANIFEST
    try:
        manifest = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: no SR dataset manifest (run `sonobot collect --out {folder}` first)") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: unreadable manifest ({exc})") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != DATASET_FORMAT:
        raise ValueError(f"{path}: not an SR dataset manifest (format {manifest.get('format') if isinstance(manifest, dict) else None!r})")
    if manifest.get("version") != DATASET_VERSION:
        raise ValueError(f"{path}: dataset format version {manifest.get('version')!r}, this sonobot reads version {DATASET_VERSION}")
    for key in ("collect_config", "chunks"):
        if key not in manifest:
            raise ValueError(f"{path}: manifest lacks {key!r}")
    return manifest


def read_image_shape(folders: str | Path | Sequence[str | Path]) -> tuple[int, int, int]:
    """(H, W, 3) of the frames of the dataset folder(s), from their manifests (all must agree)."""
    folders = [folders] if isinstance(folders, (str, Path)) else list(folders)
    shapes = {}
    for folder in folders:
        for entry in read_manifest(folder)["chunks"].values():
            shapes.setdefault(tuple(entry["image_shape"]), Path(folder) / entry["file"])
    if not shapes:
        raise ValueError(f"data: no finished chunk in {[str(f) for f in folders]}")
    if len(shapes) > 1:
        raise ValueError(f"data: frames of different shapes {sorted(shapes)} (e.g. {sorted(map(str, shapes.values()))})")
    return next(iter(shapes))


@dataclass
class SRDataset:
    """An SR dataset in memory: frames once, transitions as indices into them."""

    frames: np.ndarray
    """(F, ...) the camera frames, as stored (uint8 HWC) or as transformed at load time."""
    frame_episode: np.ndarray
    """(F,) episode id of each frame."""
    frame_step: np.ndarray
    """(F,) agent step of each frame (0 = reset)."""
    force: np.ndarray
    """(F, 3) measured contact force (N, world frame) at each frame."""
    normal_force: np.ndarray
    """(F,) normal force (N) at each frame."""
    in_contact: np.ndarray
    """(F,) probe touches the phantom."""
    us_coupled: np.ndarray
    """(F,) a US image exists."""
    us_similarity: np.ndarray
    """(F,) mutual information (nats) of US image and template."""
    probe_offset: np.ndarray
    """(F, 3) probe position minus target position (m, world frame) at each frame; NaN
    where the data was collected without it (see :data:`ADDED_KEYS`)."""
    yaw_feature: np.ndarray
    """(F, 3) the phantom's yaw as (sin kψ, cos kψ, k), (0, 0, 0) where no yaw can be seen
    (the dome), NaN where the data was collected without it (see :func:`yaw_feature`)."""
    t_frame: np.ndarray
    """(N,) frame index of I_t of each transition; I_{t+1} is t_frame + 1."""
    action: np.ndarray
    """(N, 3) action of each transition (env units)."""
    reward: np.ndarray
    """(N,) reward R_t of each transition."""
    reward_safety: np.ndarray
    """(N,) the safety-penalty term of R_t (<= 0; nonzero only where a safety stop ended
    the episode)."""
    terminated: np.ndarray
    """(N,) the transition ended its episode."""
    episode_id: np.ndarray
    """(E,) episode ids, in storage order."""
    episode_policy: np.ndarray
    """(E,) behaviour policy kind of each episode."""
    image_shape: tuple[int, int, int]
    """(H, W, 3) of the stored camera frames (pixels), before any load-time transform."""

    @property
    def n_frames(self) -> int:
        return len(self.frame_episode)

    @property
    def n_transitions(self) -> int:
        return len(self.reward)

    def reward_target(self, target: str) -> np.ndarray:
        """(N,) the reward the predictor learns: "full" R_t, or "dense" R_t without its
        safety-penalty term (see :attr:`SRTrainConfig.reward_target`)."""
        if target == "full":
            return self.reward
        if target == "dense":
            return self.reward - self.reward_safety
        raise ValueError(f"reward target must be 'full' or 'dense', got {target!r}")

    @property
    def transition_episode(self) -> np.ndarray:
        """(N,) episode id of each transition."""
        return self.frame_episode[self.t_frame]

    def us_state(self) -> np.ndarray:
        """(F, 2) float32 US state per frame: coupled (0/1), similarity (nats)."""
        return np.stack([self.us_coupled.astype(np.float32), self.us_similarity.astype(np.float32)], axis=1)


def load_dataset(folders: str | Path | Sequence[str | Path], frame_transform: Callable[[np.ndarray], np.ndarray] | None = None, progress: bool = False) -> SRDataset:
    """Load every finished chunk of one or more dataset folders.

    frame_transform: applied to each chunk's uint8 (n, H, W, 3) frames as it is read (e.g.
    downsampling to the model's input), so the full-size images never sit in memory at once.
    Episode ids of the second and later folders are shifted past those of the folders
    before them, so ids stay unique (collect extra folders with another ``--seed``).
    """
    folders = [folders] if isinstance(folders, (str, Path)) else list(folders)
    if not folders:
        raise ValueError("data: at least one dataset folder is needed")
    parts, shape = [], None
    episode_offset = 0
    paths = []
    for folder in folders:
        manifest = read_manifest(folder)
        chunks = sorted(manifest["chunks"].values(), key=lambda c: c["chunk"])
        if not chunks:
            raise ValueError(f"{Path(folder) / MANIFEST}: the dataset has no finished chunk yet")
        paths += [(Path(folder) / c["file"], episode_offset) for c in chunks]
        episode_offset += int(manifest["collect_config"]["episodes"])
    iterator = paths
    if progress:
        from tqdm import tqdm

        iterator = tqdm(paths, desc="load", unit="chunk")
    for path, offset in iterator:
        arrays = read_chunk(path)
        if shape is None:
            shape = tuple(arrays["frames"].shape[1:])
        elif tuple(arrays["frames"].shape[1:]) != shape:
            raise ValueError(f"{path}: frames of shape {arrays['frames'].shape[1:]}, other chunks have {shape}")
        arrays["frame_episode"] = arrays["frame_episode"] + offset
        arrays["episode_id"] = arrays["episode_id"] + offset
        if frame_transform is not None:
            arrays["frames"] = frame_transform(arrays["frames"])
        parts.append(arrays)
    joined = concat_parts(parts)
    return SRDataset(image_shape=shape, **joined)
