"""Session 14: the probe-target offset read from the frozen SR state by an MLP instead of the
linear probe: how much of the offset the state holds for a nonlinear reader such as the
policy. The same frames and split as offset_breakdown.py and offset_ceiling.py.

    python results/keypoints_s14/state_mlp_probe.py SR.pt [SR.pt ...] > results/keypoints_s14/state_mlp_probe.txt  (from the repository root)
"""

import sys

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sonobot.representation.checkpoint import load_sr_checkpoint
from sonobot.representation.config import SRTrainConfig
from sonobot.representation.report import latents
from sonobot.representation.train import prepare

from offset_breakdown import FOLDERS, rms

EPOCHS = 60


def main(paths: list[str]) -> None:
    torch.manual_seed(0)
    for path in paths:
        ckpt = load_sr_checkpoint(path)
        data = prepare(FOLDERS, ckpt.config, ckpt.train_config or SRTrainConfig(), progress=False)
        ds = data.ds
        z_i, z_r = latents(ckpt.model, ds.frames)
        X = np.concatenate([z_i, z_r], axis=1)
        X = (X - X.mean(axis=0)) / (X.std(axis=0) + 1e-6)
        lateral = ds.probe_offset[:, :2].astype(np.float64) * 1000.0
        rows = np.isfinite(lateral).all(axis=1) & (np.linalg.norm(np.nan_to_num(lateral), axis=1) <= 50.0)
        in_train = np.isin(ds.frame_episode, data.train_episodes)
        train, test = np.flatnonzero(rows & in_train), np.flatnonzero(rows & ~in_train)
        x, y = torch.from_numpy(X.astype(np.float32)), torch.from_numpy((np.nan_to_num(lateral) / 20.0).astype(np.float32))
        net = nn.Sequential(nn.Linear(X.shape[1], 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 2))
        opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
        rng = np.random.default_rng(0)
        for epoch in range(EPOCHS):
            for b in np.array_split(rng.permutation(train), max(1, len(train) // 256)):
                loss = F.mse_loss(net(x[b]), y[b])
                opt.zero_grad()
                loss.backward()
                opt.step()
        with torch.no_grad():
            err = net(x[test]).numpy().astype(np.float64) * 20.0 - lateral[test]
            err_train = net(x[train]).numpy().astype(np.float64) * 20.0 - lateral[train]
        contact = ds.in_contact[test]
        close = np.linalg.norm(lateral[test], axis=1) <= 10.0
        print(f"{path}: MLP probe ({EPOCHS} epochs) held-out {len(test)} frames: {rms(err):.2f} mm; in contact {rms(err[contact]):.2f} mm; "
              f"within 10 mm {rms(err[close]):.2f} mm; on its training frames {rms(err_train):.2f} mm")


if __name__ == "__main__":
    main(sys.argv[1:])
