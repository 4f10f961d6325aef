"""Training: batching of I_t/I_{t+1}, episode split, the end-to-end command and its report."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from sonobot.cli import main
from sonobot.representation.checkpoint import load_sr_checkpoint
from sonobot.representation.dataset import load_dataset
from sonobot.representation.probe import Ridge, r2_score, ridge_probe
from sonobot.representation.train import REPORT_NAME, pack_batches, segments, split_episodes, train_sr

from .conftest import TINY_MODEL, TINY_TRAIN


def test_batches_pair_each_transition_with_its_own_frames(stub_dataset):
    ds = load_dataset(stub_dataset)
    idx = np.arange(ds.n_transitions)
    segs = segments(idx, ds.transition_episode, 3, np.random.default_rng(0))
    assert all(len(s) <= 3 and len(set(ds.transition_episode[s])) == 1 for s in segs)
    seen, n_frames = [], 0
    for frames, a, b, trans in pack_batches(segs, ds.t_frame, 10):
        np.testing.assert_array_equal(frames[a], ds.t_frame[trans])
        np.testing.assert_array_equal(frames[b], ds.t_frame[trans] + 1)
        seen.append(trans)
        n_frames += len(frames)
    np.testing.assert_array_equal(np.sort(np.concatenate(seen)), idx)  # every transition once
    assert n_frames == ds.n_transitions + len(segs)  # a segment of L transitions encodes L + 1 frames


def test_split_holds_out_whole_episodes():
    train, val = split_episodes(np.arange(10), 0.2, seed=0)
    assert len(val) == 2 and set(train) | set(val) == set(range(10)) and not set(train) & set(val)
    np.testing.assert_array_equal(split_episodes(np.arange(10), 0.2, seed=0)[1], val)
    with pytest.raises(ValueError, match="at least 2 episodes"):
        split_episodes(np.array([3]), 0.2, seed=0)


def test_train_sr_writes_checkpoint_and_report(stub_dataset, tmp_path):
    out = tmp_path / "sr.pt"
    report = train_sr(stub_dataset, out, TINY_TRAIN, TINY_MODEL, progress=False, timing=False)
    ckpt = load_sr_checkpoint(out, image_size=32)
    assert ckpt.config == TINY_MODEL and ckpt.metadata["val_episodes"]
    on_disk = json.loads((tmp_path / REPORT_NAME).read_text())
    assert on_disk["reward_prediction"]["r2_val"] == report["reward_prediction"]["r2_val"]
    assert (tmp_path / on_disk["reconstruction_png"]).stat().st_size > 0
    assert len(on_disk["history"]) == TINY_TRAIN.epochs
    probe = on_disk["linear_probe"]
    assert probe["targets"] == ["force_x", "force_y", "force_z", "us_coupled", "us_similarity"]
    assert probe["state_256"]["dim"] == 32 and probe["image_latent"]["dim"] == 16
    assert on_disk["dataset"]["val_episodes"] == 2 and on_disk["timing"]["train_frames_per_s"] > 0
    ds = load_dataset(stub_dataset)
    train_frames = ~np.isin(ds.frame_episode, ckpt.metadata["val_episodes"])
    images = torch.from_numpy(ds.frames[train_frames]).permute(0, 3, 1, 2)
    states = ckpt.model.state_encoder()(images).numpy()  # standardized over the training frames
    np.testing.assert_allclose(states.mean(axis=0), 0.0, atol=1e-3)
    np.testing.assert_allclose(states.std(axis=0), 1.0, atol=1e-2)


def test_cli_train_sr(stub_dataset, tmp_path, capsys):
    out = tmp_path / "cli" / "sr.pt"
    code = main(["train-sr", "--data", stub_dataset, "--out", str(out), "--epochs", "1", "--batch-size", "16", "--model-size", "16",
                 "--channels", "4", "4", "4", "--latent-dim", "8", "--precision", "fp32", "--threads", "1", "--val-fraction", "0.25", "--no-progress",
                 "--keypoints", "2"])
    assert code == 0 and out.is_file() and "reward R²" in capsys.readouterr().out
    assert load_sr_checkpoint(out).config.keypoints == 2
    assert main(["train-sr", "--data", str(tmp_path / "nothing"), "--out", str(out)]) == 2  # clear error, no traceback


def test_ridge_probe_and_r2():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(200, 4))
    Y = np.stack([X @ np.array([1.0, -2.0, 0.0, 0.5]), np.full(200, 3.0)], axis=1)
    r2 = r2_score(Y[150:], Ridge(1e-6).fit(X[:150], Y[:150]).predict(X[150:]))
    assert r2[0] > 0.999 and np.isnan(r2[1])  # constant target: R² undefined
    res = ridge_probe(X[:150], Y[:150], X[150:], Y[150:], np.repeat(np.arange(15), 10))
    assert res["r2"][0] > 0.99 and res["r2"][1] is None


def test_training_ends_with_the_weights_of_the_best_validation_epoch(stub_dataset, tmp_path):
    from dataclasses import replace

    from sonobot.representation.train import evaluate, prepare

    cfg = replace(TINY_TRAIN, epochs=4, learning_rate=0.05)
    report = train_sr(stub_dataset, tmp_path / "sr.pt", cfg, TINY_MODEL, progress=False, timing=False)
    losses = [h["val_recon_bce"] + h["val_reward_loss"] for h in report["history"]]
    assert report["kept_epoch"] == int(np.argmin(losses)) + 1
    ckpt = load_sr_checkpoint(tmp_path / "sr.pt", image_size=32)
    data = prepare([stub_dataset], TINY_MODEL, cfg, progress=False)
    ds = data.ds
    val_idx = np.flatnonzero(~data.train_mask)
    batches = list(pack_batches(segments(val_idx, ds.transition_episode, cfg.segment_length, None), ds.t_frame, 512))
    reward_norm = ckpt.model.normalize_reward(torch.from_numpy(ds.reward_target(cfg.reward_target)))
    val = evaluate(ckpt.model, ds.frames, batches, reward_norm, cfg)
    assert val["recon_bce"] + val["reward_loss"] == pytest.approx(min(losses), abs=2e-5)
