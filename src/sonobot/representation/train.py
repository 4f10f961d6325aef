"""``sonobot train-sr``: fit the autoencoder and the reward predictor, write checkpoint + report.

Both parts train jointly (one optimizer, loss = BCE(reconstruction) + w · reward loss, plus
with ``--offset-weight`` an auxiliary probe-target offset loss on S^R and with
``--yaw-weight`` one on the phantom's yaw, see :attr:`SRTrainConfig.offset_weight` and
:attr:`SRTrainConfig.yaw_weight`) on the training episodes; whole episodes are held out
for validation and for the report.
A batch is made of contiguous segments of episodes: a segment of L transitions needs
L + 1 frames, each encoded once, so I_t and I_{t+1} cost ~1 encoder pass per transition.

Written next to the checkpoint (``--out``):

* ``sr_report.json``: dataset, configs, per-epoch losses, timings (training frames/s,
  encoder ms/frame), reward-prediction R² on held-out episodes, linear-probe R² of force
  and US state from the 256-D state, from S^I alone and from S^R alone; the offset probe
  (lateral probe-target offset, mm, near the target) where the data record the offset,
  and the yaw probe (phantom yaw, degrees) where they record the yaw;
* ``sr_reconstruction.png``: held-out frames (top) beside their reconstructions (bottom).

Example::

    sonobot train-sr --data data/sr --out models/sr.pt --epochs 5
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import torch
import torch.nn.functional as F

from sonobot.representation.checkpoint import save_sr_checkpoint
from sonobot.representation.config import SRModelConfig, SRTrainConfig, config_to_dict
from sonobot.representation.dataset import SRDataset, load_dataset, read_image_shape
from sonobot.representation.models import SRModel, area_downsample
from sonobot.representation.report import encoder_timing, frame_inputs, latents, offset_report, probe_report, reconstruction_grid, reward_report, write_png, yaw_report

REPORT_NAME = "sr_report.json"
RECONSTRUCTION_NAME = "sr_reconstruction.png"


def native_bf16() -> bool:
    """Whether this CPU computes bfloat16 natively (AMX or AVX512-BF16)."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = next((line for line in f if line.startswith("flags")), "").split()
    except OSError:
        return False
    return "amx_bf16" in flags or "avx512_bf16" in flags


def use_bf16(precision: str) -> bool:
    return precision == "bf16" or (precision == "auto" and native_bf16())


def input_cache(cfg: SRModelConfig):
    """Load-time frame transform: uint8 (n, H, W, 3) -> the networks' input before the /255
    scaling, (n, 3, s, s): uint8 when no downsampling, else float16 area means (exact for a
    factor of 2: multiples of 1/4 up to 255)."""

    def transform(frames: np.ndarray) -> np.ndarray:
        if frames.shape[1:] != (cfg.image_size, cfg.image_size, 3):
            raise ValueError(f"frames of shape {frames.shape[1:]} do not match image_size {cfg.image_size}")
        chw = torch.from_numpy(frames).permute(0, 3, 1, 2)
        if cfg.downsample == 1:
            return chw.contiguous().numpy()
        return area_downsample(chw.float(), cfg.downsample).to(torch.float16).numpy()

    return transform


def split_episodes(episodes: np.ndarray, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(train ids, validation ids): a seeded random ``val_fraction`` of the episodes, at
    least one, held out."""
    episodes = np.unique(episodes)
    if len(episodes) < 2:
        raise ValueError(f"data: need at least 2 episodes to hold some out for validation, got {len(episodes)}")
    n_val = min(len(episodes) - 1, max(1, int(round(val_fraction * len(episodes)))))
    perm = np.random.default_rng(seed).permutation(episodes)
    return np.sort(perm[n_val:]), np.sort(perm[:n_val])


def segments(transitions: np.ndarray, trans_episode: np.ndarray, length: int, rng: np.random.Generator | None) -> list[np.ndarray]:
    """Cut the (sorted) transition indices into runs of at most `length` consecutive steps of
    one episode; with `rng`, each episode's cut points start at a random offset."""
    out: list[np.ndarray] = []
    if len(transitions) == 0:
        return out
    breaks = np.flatnonzero((np.diff(transitions) != 1) | (np.diff(trans_episode[transitions]) != 0)) + 1
    for run in np.split(transitions, breaks):
        offset = int(rng.integers(0, length)) if rng is not None else 0
        cuts = np.arange(offset if offset else length, len(run), length)
        out += [s for s in np.split(run, cuts) if len(s)]
    return out


def pack_batches(segs: Sequence[np.ndarray], t_frame: np.ndarray, batch_size: int) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Group segments into batches of about `batch_size` transitions. Yields
    (frame indices, position of I_t in them, position of I_{t+1}, transition indices)."""
    group: list[np.ndarray] = []
    count = 0
    for i, seg in enumerate(segs):
        group.append(seg)
        count += len(seg)
        if count >= batch_size or i == len(segs) - 1:
            frames, first, trans = [], [], []
            pos = 0
            for s in group:
                frames.append(np.arange(t_frame[s[0]], t_frame[s[-1]] + 2))
                first.append(pos + np.arange(len(s)))
                trans.append(s)
                pos += len(s) + 1
            a = np.concatenate(first)
            yield np.concatenate(frames), a, a + 1, np.concatenate(trans)
            group, count = [], 0


@dataclass
class OffsetHead:
    """The auxiliary read-out of :attr:`SRTrainConfig.offset_weight` and
    :attr:`SRTrainConfig.yaw_weight` (training only): a linear map from S^R to the clipped,
    scaled probe-target offset (3) and, with the yaw loss, the phantom's yaw feature (2)."""

    head: torch.nn.Linear
    """S^R -> the 3 scaled offset components (and the 2 yaw components)."""
    targets: torch.Tensor
    """(F, 3 or 5) float32: probe_offset clipped to ±offset_clip and divided by it, then the
    yaw feature (sin kψ, cos kψ); 0 where a component is not scored."""
    weights: torch.Tensor
    """(F, 3 or 5) float32 loss weight of each component: offset_weight / 3 for the offset,
    yaw_weight / 2 for the yaw where it can be seen, 0 elsewhere (with the offset alone the
    loss is offset_weight × the offset's MSE)."""


def offset_head(ds: SRDataset, model: SRModel, cfg: SRTrainConfig) -> OffsetHead | None:
    """The read-out for the auxiliary losses, or None when both weights are 0. Refuses data
    without what a loss needs (collected before it was recorded)."""
    if cfg.offset_weight == 0 and cfg.yaw_weight == 0:
        return None
    needs = (("probe_offset", cfg.offset_weight, "probe_position/target_position", "offset_weight", "session 8"),
             ("yaw_feature", cfg.yaw_weight, "phantom_pose", "yaw_weight", "session 9"))
    for key, weight, info_keys, option, since in needs:
        missing = int(np.isnan(getattr(ds, key)).any(axis=1).sum()) if weight else 0
        if missing:
            raise ValueError(f"data: {missing} of {ds.n_frames} frames have no {key} (collected before sonobot recorded it in {since}, "
                             f"or from an env without {info_keys}); recollect with `sonobot collect`, or train with {option} 0")
    offset = np.clip(np.nan_to_num(ds.probe_offset), -cfg.offset_clip, cfg.offset_clip) / cfg.offset_clip
    parts, weights = [offset], [np.full(offset.shape, cfg.offset_weight / 3.0)]
    if cfg.yaw_weight:
        yaw = np.nan_to_num(ds.yaw_feature[:, :2])
        seen = (ds.yaw_feature[:, 2:] > 0).astype(np.float64)  # order 0: the dome, no yaw to see
        parts.append(yaw)
        weights.append(np.repeat(seen * cfg.yaw_weight / 2.0, 2, axis=1))
    targets = torch.from_numpy(np.concatenate(parts, axis=1)).float()
    return OffsetHead(torch.nn.Linear(model.config.latent_dim, targets.shape[1]), targets,
                      torch.from_numpy(np.concatenate(weights, axis=1)).float())


def batch_losses(model: SRModel, inputs: np.ndarray, batch: tuple, reward_norm: torch.Tensor, cfg: SRTrainConfig, bf16: bool,
                 offset: OffsetHead | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(reconstruction BCE per pixel, reward loss on the normalized reward, the weighted
    auxiliary loss of `offset` — 0 without it) of one batch."""
    frames, a, b, trans = batch
    x = frame_inputs(inputs, frames)
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        _, logits = model.autoencoder(x)
        z_r = model.reward_model.encoder(x)
        pred = model.reward_model.predict(z_r[torch.from_numpy(a)], z_r[torch.from_numpy(b)])
        pred_offset = offset.head(z_r) if offset is not None else None
    recon = F.binary_cross_entropy_with_logits(logits.float(), x)
    target = reward_norm[torch.from_numpy(trans)]
    reward = F.mse_loss(pred.float(), target) if cfg.reward_loss == "mse" else F.huber_loss(pred.float(), target)
    if offset is not None:
        idx = torch.from_numpy(frames)
        aux = (offset.weights[idx] * (pred_offset.float() - offset.targets[idx]) ** 2).sum(dim=1).mean()
    else:
        aux = torch.zeros(())
    return recon, reward, aux


def total_loss(cfg: SRTrainConfig, recon, reward, aux):
    """The training objective from the three batch losses (tensors or floats; `aux` is
    already weighted)."""
    return recon + cfg.reward_weight * reward + aux


LOSS_NAMES = ("recon_bce", "reward_loss", "aux_loss")
"""Names of the three batch losses in the history ("aux_loss": offset_weight × the offset
MSE + yaw_weight × the yaw MSE, only where either weight is set; runs before session 9 call
its offset-only form, unweighted, "offset_loss")."""


@torch.no_grad()
def evaluate(model: SRModel, inputs: np.ndarray, batches: list[tuple], reward_norm: torch.Tensor, cfg: SRTrainConfig,
             offset: OffsetHead | None = None) -> dict[str, float]:
    """Mean losses over `batches` (weighted by transitions), fp32, eval mode."""
    model.eval()
    total = np.zeros(3)
    n = 0
    for batch in batches:
        k = len(batch[3])
        total += k * np.array([float(v) for v in batch_losses(model, inputs, batch, reward_norm, cfg, False, offset)])
        n += k
    return {key: round(float(v) / max(n, 1), 5) for key, v in zip(LOSS_NAMES, total)}


@dataclass
class TrainingData:
    """A dataset ready for training: cached network inputs and the episode split."""

    ds: SRDataset
    """The dataset; ``ds.frames`` holds the network inputs before /255, (F, 3, s, s)."""
    train_episodes: np.ndarray
    """Episode ids trained on."""
    val_episodes: np.ndarray
    """Episode ids held out (validation and report)."""
    train_mask: np.ndarray
    """(N,) the transition belongs to a training episode."""


def prepare(folders: Sequence[str | Path], model_cfg: SRModelConfig, cfg: SRTrainConfig, progress: bool) -> TrainingData:
    """Load `folders` at the model's input size and split their episodes."""
    shape = read_image_shape(folders)
    if shape != (model_cfg.image_size, model_cfg.image_size, 3):
        raise ValueError(f"data: frames are {shape}, the model config expects ({model_cfg.image_size}, {model_cfg.image_size}, 3)")
    ds = load_dataset(folders, frame_transform=input_cache(model_cfg), progress=progress)
    train_eps, val_eps = split_episodes(ds.episode_id, cfg.val_fraction, cfg.seed)
    train_mask = np.isin(ds.transition_episode, train_eps)
    if train_mask.all() or not train_mask.any():
        raise ValueError("data: the training or the validation episodes have no transitions")
    return TrainingData(ds, train_eps, val_eps, train_mask)


def fit(model: SRModel, data: TrainingData, cfg: SRTrainConfig, progress: bool) -> dict[str, Any]:
    """Train `model` in place; returns the per-epoch history and throughput figures."""
    ds = data.ds
    trans_ep = ds.transition_episode
    train_idx, val_idx = np.flatnonzero(data.train_mask), np.flatnonzero(~data.train_mask)
    target = ds.reward_target(cfg.reward_target)
    rewards = target[train_idx].astype(np.float64)
    model.set_reward_normalization(float(rewards.mean()), float(max(rewards.std(), 1e-6)))
    reward_norm = model.normalize_reward(torch.from_numpy(target))
    offset = offset_head(ds, model, cfg)
    params = list(model.parameters()) + (list(offset.head.parameters()) if offset is not None else [])
    opt = torch.optim.Adam(params, lr=cfg.learning_rate, weight_decay=cfg.weight_decay)
    bf16 = use_bf16(cfg.precision)
    rng = np.random.default_rng(cfg.seed)
    val_batches = list(pack_batches(segments(val_idx, trans_ep, cfg.segment_length, None), ds.t_frame, 512))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.epochs * len(train_idx), desc="train-sr", unit="frame", unit_scale=True, dynamic_ncols=True)
    history: list[dict[str, Any]] = []
    seen = {"transitions": 0, "encoded_frames": 0}
    seconds, stopped = 0.0, False
    best: tuple[float, int, dict] | None = None  # (validation loss, epoch, weights)
    deadline = time.perf_counter() + 60 * cfg.max_minutes if cfg.max_minutes else None
    try:
        for epoch in range(1, cfg.epochs + 1):
            model.train()
            segs = segments(train_idx, trans_ep, cfg.segment_length, rng)
            t0 = time.perf_counter()
            sums, count = np.zeros(3), 0
            for batch in pack_batches([segs[i] for i in rng.permutation(len(segs))], ds.t_frame, cfg.batch_size):
                losses = batch_losses(model, ds.frames, batch, reward_norm, cfg, bf16, offset)
                opt.zero_grad(set_to_none=True)
                total_loss(cfg, *losses).backward()
                opt.step()
                k = len(batch[3])
                sums += k * np.array([v.item() for v in losses])
                count += k
                seen["transitions"] += k
                seen["encoded_frames"] += len(batch[0])
                if bar is not None:
                    bar.update(k)
                    bar.set_postfix(epoch=epoch, bce=f"{sums[0] / count:.4f}", reward=f"{sums[1] / count:.3f}")
                stopped = deadline is not None and time.perf_counter() > deadline
                if stopped:
                    break
            seconds += time.perf_counter() - t0
            val = evaluate(model, ds.frames, val_batches, reward_norm, cfg, offset)
            names = LOSS_NAMES if offset is not None else LOSS_NAMES[:2]
            entry: dict[str, Any] = {"epoch": epoch}
            entry.update({f"train_{name}": round(float(v) / max(count, 1), 5) for name, v in zip(names, sums)})
            entry.update({f"val_{name}": val[name] for name in names})
            entry["seconds"] = round(time.perf_counter() - t0, 2)
            history.append(entry)
            val_loss = total_loss(cfg, *(val[name] for name in LOSS_NAMES))
            if cfg.keep_best and (best is None or val_loss < best[0]):
                best = (val_loss, epoch, {k: v.detach().clone() for k, v in model.state_dict().items()})
            if stopped:
                break
    finally:
        if bar is not None:
            bar.close()
    if best is not None and best[1] != history[-1]["epoch"]:
        model.load_state_dict(best[2])
    model.eval()
    fps = seen["transitions"] / seconds if seconds else float("nan")
    return {
        "history": history,
        "kept_epoch": best[1] if best is not None else (history[-1]["epoch"] if history else 0),
        "precision": "bf16" if bf16 else "fp32",
        "stopped_early": stopped,
        "timing": {
            "train_seconds": round(seconds, 1),
            "train_frames_per_s": round(fps, 1),
            "encoded_frames_per_s": round(seen["encoded_frames"] / seconds, 1) if seconds else None,
            "minutes_per_epoch_of_100k_frames": round(1e5 / fps / 60, 2) if seconds else None,
            "torch_threads": torch.get_num_threads(),
        },
    }


def train_sr(data: str | Path | Sequence[str | Path], out: str | Path, cfg: SRTrainConfig = SRTrainConfig(), model_cfg: SRModelConfig | None = None, progress: bool = True, timing: bool = True) -> dict[str, Any]:
    """Train on the dataset folder(s) `data`, save the checkpoint `out`, write the report
    beside it; returns the report. `model_cfg` defaults to :class:`SRModelConfig` at the
    data's image size; its ``image_size`` must match the data."""
    t_start = time.perf_counter()
    folders = [data] if isinstance(data, (str, Path)) else list(data)
    out = Path(out)
    if out.is_dir():
        raise ValueError(f"out: {out} is a folder; give the checkpoint file name (e.g. {out / 'sr.pt'})")
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    model_cfg = model_cfg or default_model_config(folders)
    prepared = prepare(folders, model_cfg, cfg, progress)
    torch.manual_seed(cfg.seed)
    model = SRModel(model_cfg)
    result = fit(model, prepared, cfg, progress)
    meta: dict[str, Any] = {"data": [str(f) for f in folders], "val_episodes": prepared.val_episodes.tolist()}
    save_sr_checkpoint(out, model, cfg, meta)  # the weights are safe before the report runs (no state normalization yet)

    ds = prepared.ds
    z_i, z_r = latents(model, ds.frames)
    train_frames = np.isin(ds.frame_episode, prepared.train_episodes)
    states = np.concatenate([z_i, z_r], axis=1)[train_frames]
    model.set_state_normalization(torch.from_numpy(states.mean(axis=0)), torch.from_numpy(states.std(axis=0) + 1e-6))
    report: dict[str, Any] = {
        "checkpoint": str(out),
        "dataset": {
            "folders": meta["data"],
            "episodes": int(len(ds.episode_id)),
            "frames": ds.n_frames,
            "transitions": ds.n_transitions,
            "image_shape": list(ds.image_shape),
            "train_episodes": int(len(prepared.train_episodes)),
            "val_episodes": int(len(prepared.val_episodes)),
            "policies": {str(k): int(v) for k, v in zip(*np.unique(ds.episode_policy, return_counts=True))},
        },
        "model_config": config_to_dict(model_cfg),
        "train_config": config_to_dict(cfg),
        **result,
        "reward_prediction": reward_report(model, ds, z_r, prepared.train_mask, cfg.reward_target),
        "linear_probe": probe_report(ds, z_i, z_r, train_frames),
        "offset_probe": offset_report(ds, z_i, z_r, train_frames),
        "yaw_probe": yaw_report(ds, z_i, z_r, train_frames),
    }
    if timing:
        report["timing"]["state_encoder"] = encoder_timing(model.state_encoder())
    val_frames = np.flatnonzero(~train_frames)
    show = val_frames[np.linspace(0, len(val_frames) - 1, min(8, len(val_frames))).astype(int)]
    write_png(out.parent / RECONSTRUCTION_NAME, reconstruction_grid(model, ds.frames, show))
    report["reconstruction_png"] = RECONSTRUCTION_NAME
    report["timing"]["total_seconds"] = round(time.perf_counter() - t_start, 1)
    meta["metrics"] = {"reward_r2_val": report["reward_prediction"]["r2_val"], "probe_mean_r2_state": report["linear_probe"]["state_256"]["mean_r2"]}
    save_sr_checkpoint(out, model, cfg, meta)
    (out.parent / REPORT_NAME).write_text(json.dumps(report, indent=1) + "\n")
    return report


def default_model_config(folders: Sequence[str | Path], **options: Any) -> SRModelConfig:
    """SRModelConfig for the data's image size; ``model_size`` is capped at it."""
    side = read_image_shape(folders)[0]
    model_size = min(options.pop("model_size", SRModelConfig.model_size), side)
    return SRModelConfig(image_size=side, model_size=model_size, **options)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d, m = SRTrainConfig(), SRModelConfig()
    parser.add_argument("--data", nargs="+", required=True, metavar="DIR", help="dataset folder(s) written by `sonobot collect`")
    parser.add_argument("--out", required=True, metavar="CKPT", help="checkpoint file to write; the report goes beside it")
    parser.add_argument("--epochs", type=int, default=d.epochs, help=f"passes over the training transitions (default {d.epochs})")
    parser.add_argument("--batch-size", type=int, default=d.batch_size, help=f"transitions per step (default {d.batch_size})")
    parser.add_argument("--seed", type=int, default=d.seed, help=f"seed of split, weights, batch order (default {d.seed})")
    parser.add_argument("--val-fraction", type=float, default=d.val_fraction, help=f"fraction of episodes held out (default {d.val_fraction})")
    parser.add_argument("--lr", type=float, default=d.learning_rate, help=f"Adam learning rate (default {d.learning_rate})")
    parser.add_argument("--reward-target", choices=("dense", "full"), default=d.reward_target, help=f"reward the predictor learns: dense = without the safety penalty (default {d.reward_target}; see SRTrainConfig.reward_target)")
    parser.add_argument("--reward-loss", choices=("mse", "huber"), default=d.reward_loss, help=f"loss on the normalized reward (default {d.reward_loss})")
    parser.add_argument("--model-size", type=int, default=m.model_size, help=f"side (pixels) the networks run at (default {m.model_size})")
    parser.add_argument("--channels", type=int, nargs=3, default=m.channels, metavar=("C1", "C2", "C3"), help=f"conv channels (default {' '.join(map(str, m.channels))})")
    parser.add_argument("--latent-dim", type=int, default=m.latent_dim, help=f"size of S^I and of S^R each (default {m.latent_dim})")
    parser.add_argument("--keypoints", type=int, default=m.keypoints,
                        help=f"spatial-softmax keypoints per encoder (default {m.keypoints}: the paper's encoder; see SRModelConfig.keypoints)")
    parser.add_argument("--precision", choices=("auto", "fp32", "bf16"), default=d.precision, help="training arithmetic (default auto: bf16 where the CPU has it natively)")
    parser.add_argument("--threads", type=int, default=d.threads, help=f"torch threads, 0 for torch's choice (default {d.threads}; see SRTrainConfig.threads)")
    parser.add_argument("--offset-weight", type=float, default=d.offset_weight,
                        help=f"weight of the auxiliary probe-target offset loss on S^R (default {d.offset_weight}: the paper's SR; see SRTrainConfig.offset_weight)")
    parser.add_argument("--yaw-weight", type=float, default=d.yaw_weight,
                        help=f"weight of the auxiliary phantom-yaw loss on S^R (default {d.yaw_weight}: none; see SRTrainConfig.yaw_weight)")
    parser.add_argument("--max-minutes", type=float, default=d.max_minutes, help="stop training after this long (default 0: no limit)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    cfg = SRTrainConfig(epochs=args.epochs, batch_size=args.batch_size, seed=args.seed, val_fraction=args.val_fraction, learning_rate=args.lr,
                        reward_target=args.reward_target, reward_loss=args.reward_loss, precision=args.precision, threads=args.threads, max_minutes=args.max_minutes,
                        offset_weight=args.offset_weight, yaw_weight=args.yaw_weight)
    model_cfg = default_model_config(args.data, model_size=args.model_size, channels=tuple(args.channels), latent_dim=args.latent_dim, keypoints=args.keypoints)
    report = train_sr(args.data, args.out, cfg, model_cfg, progress=not args.no_progress)
    rp, probe, t = report["reward_prediction"], report["linear_probe"], report["timing"]
    print(f"{args.out}: reward R² (held-out episodes) {rp['r2_val']}; probe mean R² state {probe['state_256']['mean_r2']} vs S^I {probe['image_latent']['mean_r2']}; "
          f"{t['train_frames_per_s']} frames/s; report {Path(args.out).parent / REPORT_NAME}")
    return 0
