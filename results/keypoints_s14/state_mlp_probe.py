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

from offset_breakdown import held_out_state, rms

EPOCHS = 60


def mlp_offset_reader(X: np.ndarray, lateral: np.ndarray, train: np.ndarray, stats: np.ndarray | None = None):
    """An MLP (2 x 256) fit on rows `train` of the state `X`, standardized by the mean and std
    of `stats` (default: those rows), to the lateral offset (mm); returns the function that
    reads the offset (mm) from other states. Seed torch first."""
    stats = X[train] if stats is None else stats
    mean, std = stats.mean(axis=0), stats.std(axis=0) + 1e-6
    x = torch.from_numpy(((X[train] - mean) / std).astype(np.float32))
    y = torch.from_numpy((np.nan_to_num(lateral[train]) / 20.0).astype(np.float32))
    net = nn.Sequential(nn.Linear(X.shape[1], 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 2))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    rng = np.random.default_rng(0)
    for epoch in range(EPOCHS):
        for b in np.array_split(rng.permutation(len(x)), max(1, len(x) // 256)):
            loss = F.mse_loss(net(x[b]), y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()

    @torch.no_grad()
    def read(states: np.ndarray) -> np.ndarray:
        return net(torch.from_numpy(((states - mean) / std).astype(np.float32))).numpy().astype(np.float64) * 20.0

    return read


def main(paths: list[str]) -> None:
    torch.manual_seed(0)
    for path in paths:
        ds, X, lateral, train, test = held_out_state(path)
        read = mlp_offset_reader(X, lateral, np.flatnonzero(train), stats=X)
        err, err_train = read(X[test]) - lateral[test], read(X[train]) - lateral[train]
        contact = ds.in_contact[test]
        close = np.linalg.norm(lateral[test], axis=1) <= 10.0
        print(f"{path}: MLP probe ({EPOCHS} epochs) held-out {test.sum()} frames: {rms(err):.2f} mm; in contact {rms(err[contact]):.2f} mm; "
              f"within 10 mm {rms(err[close]):.2f} mm; on its training frames {rms(err_train):.2f} mm")


if __name__ == "__main__":
    main(sys.argv[1:])
