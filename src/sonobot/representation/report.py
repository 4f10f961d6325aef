"""What ``sonobot train-sr`` reports next to the checkpoint: reconstructions, reward R²,
linear probes of force and US state, encoder speed.

Everything is computed on held-out episodes (never seen in training); the probes are fit
on the training episodes' frames.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from sonobot.representation.dataset import US_STATE_NAMES, SRDataset
from sonobot.representation.models import SRModel, StateEncoder, measure_state_encoder_ms
from sonobot.representation.probe import fit_probe, mlp_probe, r2_list, r2_score, ridge_probe

PROBE_TARGETS: tuple[str, ...] = ("force_x", "force_y", "force_z") + US_STATE_NAMES
"""Columns the linear probes recover: contact force (N, world frame) and the US state."""


def frame_inputs(inputs: np.ndarray, index: np.ndarray) -> torch.Tensor:
    """Model inputs (float, [0, 1]) of frames `index` from the training cache (0..255)."""
    return torch.from_numpy(inputs[index]).float().div_(255.0)


@torch.no_grad()
def latents(model: SRModel, inputs: np.ndarray, batch_size: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """(S^I, S^R) of every cached frame, float32 (F, latent_dim) each."""
    model.eval()
    z_i, z_r = [], []
    for start in range(0, len(inputs), batch_size):
        x = frame_inputs(inputs, np.arange(start, min(start + batch_size, len(inputs))))
        z_i.append(model.autoencoder.encoder(x).numpy())
        z_r.append(model.reward_model.encoder(x).numpy())
    return np.concatenate(z_i), np.concatenate(z_r)


@torch.no_grad()
def predicted_rewards(model: SRModel, z_r: np.ndarray, t_frame: np.ndarray) -> np.ndarray:
    """R̂_t (reward units) of the transitions whose I_t is frame `t_frame`."""
    z_t, z_next = torch.from_numpy(z_r[t_frame]), torch.from_numpy(z_r[t_frame + 1])
    return model.denormalize_reward(model.reward_model.predict(z_t, z_next)).numpy()


def _r2(y: np.ndarray, p: np.ndarray) -> float | None:
    v = float(r2_score(y, p)[0]) if len(y) else float("nan")
    return round(v, 4) if np.isfinite(v) else None


def reward_report(model: SRModel, data: SRDataset, z_r: np.ndarray, train_mask: np.ndarray, target: str) -> dict[str, Any]:
    """Reward-prediction R² on training and held-out transitions (mask over transitions):
    against the training `target`, against the env's full reward, and on the held-out
    transitions without a safety stop."""
    pred = predicted_rewards(model, z_r, data.t_frame)
    y = data.reward_target(target)
    val = ~train_mask
    calm = val & (data.reward_safety == 0)
    return {
        "target": target,
        "r2_val": _r2(y[val], pred[val]),
        "r2_train": _r2(y[train_mask], pred[train_mask]),
        "r2_val_full_reward": _r2(data.reward[val], pred[val]),
        "r2_val_without_safety_stops": _r2(data.reward[calm], pred[calm]),
        "rmse_val": round(float(np.sqrt(np.mean((y[val] - pred[val]) ** 2))), 4) if val.any() else None,
        "val_transitions": int(val.sum()),
        "val_safety_stops": int((val & (data.reward_safety != 0)).sum()),
        "reward_mean": float(model.reward_mean),
        "reward_std": float(model.reward_std),
    }


def feature_sets(z_i: np.ndarray, z_r: np.ndarray) -> dict[str, np.ndarray]:
    """What the probes read: the full state, S^I alone and S^R alone."""
    return {"state_256": np.concatenate([z_i, z_r], axis=1), "image_latent": z_i, "reward_latent": z_r}


def probe_report(data: SRDataset, z_i: np.ndarray, z_r: np.ndarray, train_frames: np.ndarray) -> dict[str, Any]:
    """Held-out R² of linear probes for force and US state from the full state, from S^I
    alone and from S^R alone (mask over frames)."""
    Y = np.concatenate([data.force, data.us_state()], axis=1).astype(np.float64)
    groups = data.frame_episode[train_frames]
    features = feature_sets(z_i, z_r)
    out: dict[str, Any] = {"targets": list(PROBE_TARGETS), "val_frames": int((~train_frames).sum())}
    for name, X in features.items():
        res = ridge_probe(X[train_frames], Y[train_frames], X[~train_frames], Y[~train_frames], groups)
        finite = [v for v in res["r2"] if v is not None]
        res["mean_r2"] = round(float(np.mean(finite)), 4) if finite else None
        res["dim"] = int(X.shape[1])
        out[name] = res
    return out


OFFSET_NEAR_M = 0.05
"""Frames whose probe is within this lateral distance (m) of the target are the ones the
offset probe scores: the precision that decides an image is the one near the target."""


OFFSET_MLP_SCALE_MM = 20.0
"""The MLP offset probe regresses offset / this (mm): offsets of tens of mm, near unit scale."""


def lateral_offset_mm(data: SRDataset, near: float = OFFSET_NEAR_M) -> tuple[np.ndarray, np.ndarray]:
    """(lateral (x, y) probe-target offset per frame in mm, (F, 2), NaN where not recorded;
    mask of the frames with one recorded within `near` (m) of the target)."""
    lateral = data.probe_offset[:, :2].astype(np.float64) * 1000.0
    return lateral, np.isfinite(lateral).all(axis=1) & (np.linalg.norm(np.nan_to_num(lateral), axis=1) <= near * 1000.0)


def offset_report(data: SRDataset, z_i: np.ndarray, z_r: np.ndarray, train_frames: np.ndarray, near: float = OFFSET_NEAR_M,
                  mlp: bool = False) -> dict[str, Any] | None:
    """Held-out linear probe of the lateral (x, y) probe-target offset (mm) from the full
    state, from S^I and from S^R, fit and scored on frames within `near` of the target:
    R² per axis and the RMS error (mm) of the offset vector. With `mlp`, the full state's
    entry also gets those of the MLP probe (:func:`sonobot.representation.probe.mlp_probe`,
    seed 0): ``mlp_r2``, ``mlp_rmse_mm``. None where fewer than 10 training or held-out
    frames qualify (as where the data has no offsets, collected before they were recorded)."""
    lateral, rows = lateral_offset_mm(data, near)
    train, test = rows & train_frames, rows & ~train_frames
    if train.sum() < 10 or test.sum() < 10:
        return None
    features = feature_sets(z_i, z_r)
    out: dict[str, Any] = {"near_mm": near * 1000.0, "train_frames": int(train.sum()), "val_frames": int(test.sum()),
                           "val_offset_rms_mm": _rms_mm(lateral[test])}
    for name, X in features.items():
        prediction, lam = fit_probe(X[train], lateral[train], X[test], data.frame_episode[train])
        err = prediction - lateral[test]
        out[name] = {"r2": r2_list(lateral[test], prediction), "lambda": lam, "rmse_mm": _rms_mm(err)}
    if mlp:
        X = features["state_256"]
        prediction = mlp_probe(X[train], lateral[train], scale=OFFSET_MLP_SCALE_MM)(X[test])
        out["state_256"].update(mlp_r2=r2_list(lateral[test], prediction), mlp_rmse_mm=_rms_mm(prediction - lateral[test]))
    return out


def _rms_mm(err: np.ndarray) -> float:
    """RMS length (mm) of the rows of an (n, 2) error in mm, rounded for JSON."""
    return round(float(np.sqrt((err**2).sum(axis=1).mean())), 2)


def yaw_report(data: SRDataset, z_i: np.ndarray, z_r: np.ndarray, train_frames: np.ndarray) -> dict[str, Any] | None:
    """Held-out linear probe of the phantom's yaw from the full state, from S^I and from S^R:
    the probe predicts the yaw feature (sin kψ, cos kψ) and its angle gives ψ; the RMS error
    (degrees) over every frame whose yaw can be seen (not the dome). None where fewer than
    10 training or held-out frames qualify (as where the data has no yaw recorded)."""
    feature, order = data.yaw_feature[:, :2].astype(np.float64), np.nan_to_num(data.yaw_feature[:, 2].astype(np.float64))
    rows = np.isfinite(feature).all(axis=1) & (order > 0)
    train, test = rows & train_frames, rows & ~train_frames
    if train.sum() < 10 or test.sum() < 10:
        return None
    order = np.where(rows, order, 1.0)
    yaw = np.degrees(np.arctan2(feature[:, 0], feature[:, 1]) / order)
    out: dict[str, Any] = {"train_frames": int(train.sum()), "val_frames": int(test.sum()),
                           "val_yaw_rms_deg": round(float(np.sqrt((yaw[test] ** 2).mean())), 2)}
    for name, X in feature_sets(z_i, z_r).items():
        prediction, lam = fit_probe(X[train], feature[train], X[test], data.frame_episode[train])
        err = np.degrees(np.arctan2(prediction[:, 0], prediction[:, 1]) / order[test]) - yaw[test]
        out[name] = {"lambda": lam, "rmse_deg": round(float(np.sqrt((err ** 2).mean())), 2)}
    return out


def reconstruction_grid(model: SRModel, inputs: np.ndarray, index: np.ndarray, scale: int = 2) -> np.ndarray:
    """uint8 RGB image: the frames `index` (top row) above their reconstructions (bottom),
    as the network sees them (``model_size``), enlarged `scale` times, 2-pixel gaps."""
    x = frame_inputs(inputs, index)
    with torch.no_grad():
        y = model.autoencoder.reconstruct(x)
    rows = [torch.cat(list(t.permute(0, 2, 3, 1)), dim=1) for t in (x, y)]
    tiles = torch.stack(rows).clamp(0, 1).mul(255).round().to(torch.uint8).numpy()  # (2, s, n*s, 3)
    tiles = tiles.repeat(scale, axis=1).repeat(scale, axis=2)
    s = x.shape[-1] * scale
    gap = 2
    h, w = 2 * s + 3 * gap, len(index) * (s + gap) + gap
    grid = np.full((h, w, 3), 255, dtype=np.uint8)
    for r in range(2):
        for c in range(len(index)):
            grid[gap + r * (s + gap) : gap + r * (s + gap) + s, gap + c * (s + gap) : gap + c * (s + gap) + s] = tiles[r, :, c * s : (c + 1) * s]
    return grid


def write_png(path: str | Path, image: np.ndarray) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.image

    matplotlib.image.imsave(str(path), image)


def encoder_timing(encoder: StateEncoder) -> dict[str, Any]:
    """ms per frame of the state encoder (both encoders, preprocessing included), with one
    torch thread (as in a vectorized env worker) and with the current setting."""
    threads = torch.get_num_threads()
    out: dict[str, Any] = {"threads": threads}
    try:
        for n in sorted({1, threads}):
            torch.set_num_threads(n)
            for batch in (1, 256):
                out[f"ms_per_frame_batch{batch}_threads{n}"] = round(measure_state_encoder_ms(encoder, batch_size=batch), 4)
    finally:
        torch.set_num_threads(threads)
    return out
