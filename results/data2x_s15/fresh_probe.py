"""Session 15: the probe-target offset read from a frozen SR state by an MLP
(results/keypoints_s14/state_mlp_probe.py's reader), scored on data15/test_*: episodes of fresh
seeds that no SR model and no reader trained on. Each SR model's reader is fit twice, on every
frame of data9 and on every frame of data9 + data15, within 50 mm of the target, so that what the
encoder holds and what the reader saw are told apart.

    python results/data2x_s15/fresh_probe.py SR.pt [SR.pt ...] > results/data2x_s15/fresh_probe.txt  (from the repository root)
"""

import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "keypoints_s14"))
from offset_breakdown import FOLDERS, rms  # noqa: E402
from state_mlp_probe import mlp_offset_reader  # noqa: E402

from sonobot.representation.checkpoint import load_sr_checkpoint  # noqa: E402
from sonobot.representation.dataset import load_dataset  # noqa: E402
from sonobot.representation.report import latents, lateral_offset_mm  # noqa: E402
from sonobot.representation.train import input_cache  # noqa: E402

NEW = [f.replace("data9/", "data15/") for f in FOLDERS]
TEST = [f.replace("data9/", "data15/test_") for f in FOLDERS]


def states(model, cfg, folders: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(256-D state, lateral offset in mm, in contact) of the frames within 50 mm of the
    target in `folders`, loaded one folder at a time."""
    out = []
    for folder in folders:
        ds = load_dataset([folder], frame_transform=input_cache(cfg), progress=False)
        z_i, z_r = latents(model, ds.frames)
        lateral, near = lateral_offset_mm(ds)
        out.append((np.concatenate([z_i, z_r], axis=1)[near], lateral[near], ds.in_contact[near]))
    return tuple(np.concatenate(parts) for parts in zip(*out))


def main(paths: list[str]) -> None:
    torch.set_num_threads(2)
    for path in paths:
        ckpt = load_sr_checkpoint(path)
        X_test, y_test, contact = states(ckpt.model, ckpt.config, TEST)
        close = np.linalg.norm(y_test, axis=1) <= 10.0
        print(f"{path}: {len(y_test)} test frames (offset RMS {rms(y_test):.2f} mm, {contact.sum()} in contact)")
        X, y, _ = states(ckpt.model, ckpt.config, FOLDERS)
        for name, extra in [("data9", []), ("data9 + data15", NEW)]:
            if extra:
                X2, y2, _ = states(ckpt.model, ckpt.config, extra)
                X, y = np.concatenate([X, X2]), np.concatenate([y, y2])
            torch.manual_seed(0)
            read = mlp_offset_reader(X, y, np.arange(len(y)))
            err = read(X_test) - y_test
            print(f"  reader fit on {name} ({len(y)} frames): test {rms(err):.2f} mm; in contact {rms(err[contact]):.2f} mm; "
                  f"within 10 mm {rms(err[close]):.2f} mm; on its training frames {rms(read(X) - y):.2f} mm", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
