"""Session 14: how precisely does the RGB frame itself say where the target is from the probe?

A CNN trained for that alone: camera frame -> the lateral probe-target offset (x, y, mm),
supervised, on the frames within 50 mm of the target of the shipped general policy's SR data
(data9/, the same episode split as its SR model: `SRTrainConfig()` seed and validation
fraction), scored on the held-out episodes' frames. Not part of the agent (the offset is
privileged): it bounds what any state encoder of these frames could hold. Three convolutions
with stride 2, one more, then spatial-softmax keypoints beside the flattened map, an MLP.

    python results/keypoints_s14/offset_ceiling.py --size 128 --minutes 20 --seed 0 --out results/keypoints_s14/offset_ceiling_128.json
"""

import argparse
import json
import time

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sonobot.representation.config import SRTrainConfig
from sonobot.representation.dataset import load_dataset
from sonobot.representation.models import spatial_softmax
from sonobot.representation.report import lateral_offset_mm
from sonobot.representation.train import split_episodes

from offset_breakdown import FOLDERS, rms

SCALE_MM = 20.0


class OffsetNet(nn.Module):
    def __init__(self, size: int, keypoints: int = 32) -> None:
        super().__init__()
        self.convs = nn.Sequential(
            nn.Conv2d(3, 16, 5, stride=2, padding=2), nn.ReLU(), nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 64, 3, stride=2, padding=1), nn.ReLU(), nn.Conv2d(64, 64, 3, padding=1), nn.ReLU())
        self.points = nn.Conv2d(64, keypoints, 1)
        self.reduce = nn.Sequential(nn.Conv2d(64, 8, 1), nn.ReLU(), nn.MaxPool2d(2))
        side = size // 16
        self.mlp = nn.Sequential(nn.Linear(8 * side * side + 2 * keypoints, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 2))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        f = self.convs(x)
        return self.mlp(torch.cat([self.reduce(f).flatten(1), spatial_softmax(self.points(f))], dim=1))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--size", type=int, default=128, help="input side (128 = the camera's; 64 = the SR model's)")
    p.add_argument("--minutes", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--train-fraction", type=float, default=1.0, help="train on this seeded fraction of the training episodes (a learning curve)")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    factor = 128 // a.size

    def transform(frames: np.ndarray) -> np.ndarray:
        chw = torch.from_numpy(frames).permute(0, 3, 1, 2)
        return (chw if factor == 1 else F.avg_pool2d(chw.float(), factor).round().to(torch.uint8)).contiguous().numpy()

    ds = load_dataset(FOLDERS, frame_transform=transform)
    cfg = SRTrainConfig()
    train_eps, val_eps = split_episodes(ds.episode_id, cfg.val_fraction, cfg.seed)
    if a.train_fraction < 1.0:  # fewer training episodes; the held-out ones stay the same
        keep = np.random.default_rng(a.seed).permutation(train_eps)[: max(1, round(a.train_fraction * len(train_eps)))]
        train_eps = np.sort(keep)
    lateral, near = lateral_offset_mm(ds)
    train_idx = np.flatnonzero(near & np.isin(ds.frame_episode, train_eps))
    test_idx = np.flatnonzero(near & np.isin(ds.frame_episode, val_eps))
    y = torch.from_numpy((np.nan_to_num(lateral) / SCALE_MM).astype(np.float32))
    net = OffsetNet(a.size).to(memory_format=torch.channels_last)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    rng = np.random.default_rng(a.seed)
    frames = torch.from_numpy(ds.frames)

    def predict(idx: np.ndarray) -> np.ndarray:
        net.eval()
        with torch.no_grad():
            out = [net(frames[idx[i:i + 512]].float().div(255).contiguous(memory_format=torch.channels_last)) for i in range(0, len(idx), 512)]
        net.train()
        return torch.cat(out).numpy().astype(np.float64) * SCALE_MM

    def score(idx: np.ndarray) -> dict:
        err = predict(idx) - lateral[idx]
        contact = ds.in_contact[idx]
        close = np.linalg.norm(lateral[idx], axis=1) <= 10.0
        figures = {"rmse_mm": err, "in_contact_rmse_mm": err[contact], "in_contact_offset_rms_mm": lateral[idx][contact],
                   "within_10mm_rmse_mm": err[close], "within_10mm_offset_rms_mm": lateral[idx][close]}
        return {"frames": int(len(idx)), **{k: round(rms(v), 2) for k, v in figures.items()}}

    t0, history, epoch = time.perf_counter(), [], 0
    while time.perf_counter() - t0 < 60 * a.minutes:
        epoch += 1
        order = rng.permutation(train_idx)
        losses = []
        for i in range(0, len(order), 64):
            if time.perf_counter() - t0 >= 60 * a.minutes:
                break
            b = np.sort(order[i:i + 64])
            x = frames[b].float().div(255).contiguous(memory_format=torch.channels_last)
            x = x + 0.02 * torch.randn_like(x)  # a little pixel noise against memorizing frames
            loss = F.mse_loss(net(x), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        history.append({"epoch": epoch, "train_loss": round(float(np.mean(losses)), 5), "held_out": score(test_idx), "seconds": round(time.perf_counter() - t0, 1)})
        print(json.dumps(history[-1]), flush=True)
    result = {"size": a.size, "seed": a.seed, "minutes": a.minutes, "train_fraction": a.train_fraction, "train_episodes": int(len(train_eps)), "train_frames": int(len(train_idx)), "held_out": history[-1]["held_out"],
              "train_subset": score(order[:5000]), "history": history}
    json.dump(result, open(a.out, "w"), indent=1)
    print(json.dumps(result["held_out"]), json.dumps(result["train_subset"]))


if __name__ == "__main__":
    main()
