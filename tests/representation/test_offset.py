"""The probe-target offset: recorded by collection, read as NaN from older chunks, the
auxiliary offset loss of train-sr (SRTrainConfig.offset_weight) and the offset probe."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sonobot.cli import main
from sonobot.representation.config import SRTrainConfig
from sonobot.representation.dataset import CHUNK_KEYS, EpisodeRecorder, load_dataset, read_chunk
from sonobot.representation.report import offset_report
from sonobot.representation.train import REPORT_NAME, train_sr

from .conftest import TINY_MODEL, TINY_TRAIN

INFO = {"contact_force": [0, 0, -5.0], "normal_force": 5.0, "in_contact": True, "us_coupled": True, "us_similarity": 0.3}


def test_the_recorder_stores_probe_minus_target_and_nan_without_positions():
    frame = np.zeros((4, 4, 3), np.uint8)
    rec = EpisodeRecorder(episode_id=0, policy_kind="random")
    rec.start(frame, {**INFO, "probe_position": [0.1, 0.2, 0.3], "target_position": [0.12, 0.15, 0.1]})
    rec.step([0, 0, 0], 0.0, False, frame, INFO)  # an env without positions
    offset = rec.arrays()["probe_offset"]
    np.testing.assert_allclose(offset[0], [-0.02, 0.05, 0.2], atol=1e-6)
    assert np.isnan(offset[1]).all() and offset.dtype == np.float32


def test_the_stub_dataset_records_the_offset_and_older_chunks_read_as_nan(stub_dataset, tmp_path):
    ds = load_dataset(stub_dataset)
    assert np.isfinite(ds.probe_offset).all() and ds.probe_offset.shape == (ds.n_frames, 3)
    arrays = read_chunk(sorted(Path(stub_dataset).glob("chunk_*.npz"))[0])
    old = tmp_path / "old.npz"
    np.savez(old, **{k: arrays[k] for k in CHUNK_KEYS if k != "probe_offset"})  # as collected before session 8
    again = read_chunk(old)
    assert again["probe_offset"].shape == (len(arrays["frames"]), 3) and np.isnan(again["probe_offset"]).all()


def test_offset_weight_is_checked():
    for bad in (-1.0, float("nan"), True, "1"):
        with pytest.raises(ValueError, match="offset_weight"):
            SRTrainConfig(offset_weight=bad)
    with pytest.raises(ValueError, match="offset_clip"):
        SRTrainConfig(offset_clip=0.0)


def test_the_offset_loss_trains_a_readout_of_s_r_and_is_refused_without_offsets(stub_dataset, tmp_path, monkeypatch):
    cfg = replace(TINY_TRAIN, epochs=3, offset_weight=1.0, keep_best=False)
    report = train_sr(stub_dataset, tmp_path / "sr.pt", cfg, TINY_MODEL, progress=False, timing=False)
    hist = report["history"]
    assert all("train_offset_loss" in h and "val_offset_loss" in h for h in hist)
    assert hist[-1]["train_offset_loss"] < hist[0]["train_offset_loss"]
    assert json.loads((tmp_path / REPORT_NAME).read_text())["train_config"]["offset_weight"] == 1.0
    plain = train_sr(stub_dataset, tmp_path / "plain.pt", TINY_TRAIN, TINY_MODEL, progress=False, timing=False)
    assert "train_offset_loss" not in plain["history"][0]  # the paper's SR: no offset loss

    import sonobot.representation.dataset as dataset

    real = dataset.read_chunk

    def without_offsets(path):
        arrays = real(path)
        arrays["probe_offset"][:] = np.nan
        return arrays

    monkeypatch.setattr(dataset, "read_chunk", without_offsets)
    with pytest.raises(ValueError, match="no probe_offset"):
        train_sr(stub_dataset, tmp_path / "nan.pt", cfg, TINY_MODEL, progress=False, timing=False)


def test_the_offset_probe_measures_lateral_precision_in_mm():
    rng = np.random.default_rng(0)
    n = 600
    offset = rng.uniform(-0.04, 0.04, (n, 3))
    good = np.concatenate([offset[:, :2] * 100 + 0.001 * rng.normal(size=(n, 2)), rng.normal(size=(n, 6))], axis=1)
    noise = rng.normal(size=(n, 8))
    data = type("D", (), {"probe_offset": offset.astype(np.float32), "frame_episode": np.repeat(np.arange(30), 20)})()
    train = data.frame_episode < 22
    sharp = offset_report(data, good, noise, train)
    blind = offset_report(data, noise, noise, train)
    assert sharp["image_latent"]["rmse_mm"] < 1.0 < 0.5 * sharp["val_offset_rms_mm"]
    assert blind["state_256"]["rmse_mm"] > 0.8 * blind["val_offset_rms_mm"]
    data.probe_offset = np.full_like(data.probe_offset, np.nan)
    assert offset_report(data, good, noise, train) is None


def test_cli_sr_offset_scores_checkpoints(stub_dataset, tmp_path, capsys):
    ckpt = tmp_path / "sr.pt"
    train_sr(stub_dataset, ckpt, replace(TINY_TRAIN, epochs=1), TINY_MODEL, progress=False, timing=False)
    out = tmp_path / "offset.json"
    assert main(["experiment", "sr-offset", "--sr", str(ckpt), "--data", stub_dataset, "--out", str(out), "--near-mm", "2000"]) == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["state_256"]["rmse_mm"] > 0 and result["val_frames"] > 0 and "lateral offset RMSE" in capsys.readouterr().out
    assert main(["experiment", "sr-offset", "--sr", str(tmp_path / "none.pt"), "--data", stub_dataset, "--out", str(out)]) == 2
    assert main(["experiment", "sr-offset", "--sr", str(ckpt), "--data", stub_dataset, "--near-mm", "0"]) == 2
