"""Session 14: the probe-target offset read from the frozen SR state by an MLP instead of the
linear probe: how much of the offset the state holds for a nonlinear reader such as the
policy. The same frames and split as offset_breakdown.py and offset_ceiling.py.

    python results/keypoints_s14/state_mlp_probe.py SR.pt [SR.pt ...] > results/keypoints_s14/state_mlp_probe.txt  (from the repository root)
"""

import sys

import numpy as np
import torch

from offset_breakdown import held_out_state, rms

from sonobot.representation.probe import MLP_EPOCHS, mlp_probe
from sonobot.representation.report import OFFSET_MLP_SCALE_MM


def mlp_offset_reader(X: np.ndarray, lateral: np.ndarray, train: np.ndarray, stats: np.ndarray | None = None):
    """`sonobot.representation.probe.mlp_probe` fit on rows `train` of the state `X` to the
    lateral offset (mm), standardized by `stats` (default: those rows); returns the function
    that reads the offset (mm) from other states. Seed torch first."""
    return mlp_probe(X[train], np.nan_to_num(lateral[train]), stats=stats, scale=OFFSET_MLP_SCALE_MM, seed=None)


def main(paths: list[str]) -> None:
    torch.manual_seed(0)
    for path in paths:
        ds, X, lateral, train, test = held_out_state(path)
        read = mlp_offset_reader(X, lateral, np.flatnonzero(train), stats=X)
        err, err_train = read(X[test]) - lateral[test], read(X[train]) - lateral[train]
        contact = ds.in_contact[test]
        close = np.linalg.norm(lateral[test], axis=1) <= 10.0
        print(f"{path}: MLP probe ({MLP_EPOCHS} epochs) held-out {test.sum()} frames: {rms(err):.2f} mm; in contact {rms(err[contact]):.2f} mm; "
              f"within 10 mm {rms(err[close]):.2f} mm; on its training frames {rms(err_train):.2f} mm")


if __name__ == "__main__":
    main(sys.argv[1:])
