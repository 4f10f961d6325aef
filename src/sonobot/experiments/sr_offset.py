"""``sonobot experiment sr-offset``: how precisely SR models encode where the target is.

For each checkpoint, the held-out linear probe of the lateral probe-target offset
(:func:`sonobot.representation.report.offset_report`) on dataset folders that record the
offset (``sonobot collect`` since session 8), and where they record the phantom's yaw
(since session 9) the yaw probe (:func:`sonobot.representation.report.yaw_report`); with
``--mlp`` also an MLP probe of the offset (what a policy's network reads; a linear probe
undersells it). The episodes are split as ``train-sr`` splits
them (the checkpoint's seed and validation fraction), so with the folders a checkpoint was
trained on, in the same order, the scored episodes are ones it never saw. Writes
``--out`` (JSON).

Example::

    sonobot experiment sr-offset --sr runs/sr_all/sr.pt runs/sr_offset/sr.pt --data data8/sr_phantom1 data8/sr_moving
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sonobot.config import add_config_arguments, config_from_args
from sonobot.representation.report import OFFSET_NEAR_M
from sonobot.utils.timing import write_json


@dataclass(frozen=True)
class Config:
    """Settings of ``sonobot experiment sr-offset``."""

    sr: tuple[str, ...] = ()
    """SR checkpoint(s) to score; none: the shipped policies' SR model."""
    data: tuple[str, ...] = ()
    """Dataset folder(s) with the probe offset recorded (at least one)."""
    near_mm: float = 1000 * OFFSET_NEAR_M
    """Score frames with the probe within this lateral distance (mm) of the target."""
    mlp: bool = False
    """Also score an MLP probe of the offset from the full state (what a policy's network can read; slower)."""
    out: str = "results/sr_offset.json"
    """JSON file to write."""

    def __post_init__(self) -> None:
        if not self.data:
            raise ValueError("give at least one dataset folder (data) with the probe offset recorded")


def add_arguments(parser) -> None:
    add_config_arguments(parser, Config)


def score(checkpoint: str | Path, folders: list[str], near_mm: float = 1000 * OFFSET_NEAR_M, mlp: bool = False) -> dict:
    """The offset probe of one checkpoint on `folders` (held-out episodes)."""
    from sonobot.representation.checkpoint import load_sr_checkpoint
    from sonobot.representation.config import SRTrainConfig
    from sonobot.representation.report import latents, offset_report, yaw_report
    from sonobot.representation.train import prepare

    ckpt = load_sr_checkpoint(checkpoint)
    cfg = ckpt.train_config or SRTrainConfig()
    data = prepare(folders, ckpt.config, cfg, progress=False)
    if np.isnan(data.ds.probe_offset).all():
        raise ValueError(f"data: {folders} record no probe offset (collected before it was recorded); recollect with `sonobot collect`")
    z_i, z_r = latents(ckpt.model, data.ds.frames)
    train_frames = np.isin(data.ds.frame_episode, data.train_episodes)
    report = offset_report(data.ds, z_i, z_r, train_frames, near=near_mm / 1000.0, mlp=mlp)
    if report is None:
        raise ValueError(f"data: too few frames near the target in {folders} to fit and score the probe")
    return {"checkpoint": str(checkpoint), "offset_weight": cfg.offset_weight, "yaw_weight": cfg.yaw_weight, "model_size": ckpt.config.model_size,
            **report, "yaw_probe": yaw_report(data.ds, z_i, z_r, train_frames)}


def run(args) -> int:
    config_from_args(args, Config)
    if not args.sr:
        from sonobot.agents.policy import PRETRAINED_DIR

        args.sr = (str(PRETRAINED_DIR / "sr.pt"),)
    if not (np.isfinite(args.near_mm) and args.near_mm > 0):
        raise ValueError(f"--near-mm must be a positive number of millimetres, got {args.near_mm!r}")
    t0 = time.perf_counter()
    results = []
    for path in args.sr:
        r = score(path, list(args.data), args.near_mm, args.mlp)
        results.append(r)
        mlp = f"; MLP probe {r['state_256']['mlp_rmse_mm']} mm" if args.mlp else ""
        print(f"{path}: lateral offset RMSE {r['state_256']['rmse_mm']} mm from the state (S^I {r['image_latent']['rmse_mm']}, "
              f"S^R {r['reward_latent']['rmse_mm']}; offsets {r['val_offset_rms_mm']} mm RMS, {r['val_frames']} held-out frames){mlp}")
        if r["yaw_probe"] is not None:
            y = r["yaw_probe"]
            print(f"{path}: phantom yaw RMSE {y['state_256']['rmse_deg']}° from the state (S^I {y['image_latent']['rmse_deg']}°, "
                  f"S^R {y['reward_latent']['rmse_deg']}°; yaws {y['val_yaw_rms_deg']}° RMS, {y['val_frames']} held-out frames)")
    write_json(Path(args.out), {"data": list(args.data), "results": results, "wall_s": round(time.perf_counter() - t0, 1)})
    print(f"wrote {args.out}")
    return 0
