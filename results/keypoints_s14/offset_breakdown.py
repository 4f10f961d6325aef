"""Session 14: where the state's error of the probe-target offset comes from. The held-out
linear probe of `sonobot experiment sr-offset` (same split, same frames within 50 mm of the
target), its error broken down by dataset folder, by phantom shape (the dome, whose yaw no
camera sees, against the others), and by contact; and the same probe fit on the training
frames scored on them (what a linear read-out can fit at all).

    python results/keypoints_s14/offset_breakdown.py SR.pt [SR.pt ...] > results/keypoints_s14/offset_breakdown.txt
"""

import sys

import numpy as np

from sonobot.representation.checkpoint import load_sr_checkpoint
from sonobot.representation.config import SRTrainConfig
from sonobot.representation.dataset import read_manifest
from sonobot.representation.probe import fit_probe
from sonobot.representation.report import latents, lateral_offset_mm
from sonobot.representation.train import prepare

FOLDERS = ["data9/sr_phantom1", "data9/sr_moving", "data9/sr_interf", "data9/sr_random_static", "data9/sr_spine"]


def rms(err: np.ndarray) -> float:
    return float(np.sqrt((err**2).sum(axis=1).mean())) if len(err) else float("nan")


def held_out_state(path: str):
    """(dataset, 256-D state per frame, lateral offset in mm, training-frame mask, held-out mask)
    of SR checkpoint `path` on FOLDERS, split as its training split them."""
    ckpt = load_sr_checkpoint(path)
    data = prepare(FOLDERS, ckpt.config, ckpt.train_config or SRTrainConfig(), progress=False)
    z_i, z_r = latents(ckpt.model, data.ds.frames)
    lateral, near = lateral_offset_mm(data.ds)  # within 50 mm
    in_train = np.isin(data.ds.frame_episode, data.train_episodes)
    return data.ds, np.concatenate([z_i, z_r], axis=1), lateral, near & in_train, near & ~in_train


def main(paths: list[str]) -> None:
    for path in paths:
        ds, X, lateral, train, test = held_out_state(path)
        # one fit; its predictions on the held-out frames, then on its own training frames
        both, lam = fit_probe(X[train], lateral[train], np.concatenate([X[test], X[train]]), ds.frame_episode[train])
        pred, fit_train = both[: test.sum()], both[test.sum():]
        err = np.full_like(lateral, np.nan)
        err[test] = pred - lateral[test]
        episodes = np.cumsum([read_manifest(f)["collect_config"]["episodes"] for f in FOLDERS])  # ids are numbered across folders
        folder = np.searchsorted(episodes, ds.frame_episode, side="right")
        dome = np.nan_to_num(ds.yaw_feature[:, 2]) == 0
        print(f"{path}: held-out {test.sum()} frames, offset RMS {rms(lateral[test]):.2f} mm, probe error {rms(err[test]):.2f} mm (ridge lambda {lam}); "
              f"on its own training frames {rms(fit_train - lateral[train]):.2f} mm")
        for name, mask in [*((f, folder == i) for i, f in enumerate(FOLDERS)), ("dome frames", dome), ("not dome", ~dome),
                           ("in contact", ds.in_contact), ("in the air", ~ds.in_contact),
                           ("within 10 mm", np.linalg.norm(np.nan_to_num(lateral), axis=1) <= 10.0)]:
            m = test & mask
            print(f"  {name:24s} {m.sum():6d} frames  offset RMS {rms(lateral[m]):6.2f} mm  probe error {rms(err[m]):6.2f} mm")


if __name__ == "__main__":
    main(sys.argv[1:])
