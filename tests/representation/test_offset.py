"""The probe-target offset and the phantom yaw: recorded by collection, read as NaN from
older chunks, the auxiliary losses of train-sr (SRTrainConfig.offset_weight, yaw_weight)
and the offset and yaw probes."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sonobot.cli import main
from sonobot.representation.config import SRTrainConfig
from sonobot.representation.dataset import CHUNK_KEYS, EpisodeRecorder, load_dataset, read_chunk, yaw_feature
from sonobot.representation.models import SRModel
from sonobot.representation.probe import mlp_probe
from sonobot.representation.report import offset_report, yaw_report
from sonobot.representation.train import REPORT_NAME, offset_head, prepare, train_sr

from .conftest import TINY_MODEL, TINY_TRAIN

INFO = {"contact_force": [0, 0, -5.0], "normal_force": 5.0, "in_contact": True, "us_coupled": True, "us_similarity": 0.3}


def test_the_recorder_stores_probe_minus_target_and_nan_without_positions():
    frame = np.zeros((4, 4, 3), np.uint8)
    rec = EpisodeRecorder(episode_id=0, policy_kind="random")
    rec.start(frame, {**INFO, "probe_position": [0.1, 0.2, 0.3], "privileged": {"target_position": [0.12, 0.15, 0.1]}})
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
    assert all("train_aux_loss" in h and "val_aux_loss" in h for h in hist)
    assert hist[-1]["train_aux_loss"] < hist[0]["train_aux_loss"]
    assert json.loads((tmp_path / REPORT_NAME).read_text())["train_config"]["offset_weight"] == 1.0
    plain = train_sr(stub_dataset, tmp_path / "plain.pt", TINY_TRAIN, TINY_MODEL, progress=False, timing=False)
    assert "train_aux_loss" not in plain["history"][0]  # the paper's SR: no offset loss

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


def test_the_mlp_probe_reads_an_offset_that_a_linear_probe_cannot():
    rng = np.random.default_rng(1)
    n = 1500
    offset = rng.uniform(-0.04, 0.04, (n, 3))
    # the state holds the offset through a fold the linear probe cannot undo (|x|, not x) and a cube
    X = np.concatenate([np.abs(offset[:, :2]) * 50, np.sign(offset[:, :2]), (offset[:, :2] * 50) ** 3, rng.normal(size=(n, 4))], axis=1)
    X[:, 2:4] *= np.abs(offset[:, :2]) > 0.03  # the sign only shows far out
    data = type("D", (), {"probe_offset": offset.astype(np.float32), "frame_episode": np.repeat(np.arange(75), 20)})()
    train = data.frame_episode < 60
    r = offset_report(data, X, X, train, mlp=True)["state_256"]
    assert r["mlp_rmse_mm"] < 0.6 * r["rmse_mm"] and min(r["mlp_r2"]) > max(r["r2"])
    assert "mlp_rmse_mm" not in offset_report(data, X, X, train)["state_256"]  # off by default
    with pytest.raises(ValueError, match="finite"):
        mlp_probe(X[:10], np.full((10, 2), np.nan))
    with pytest.raises(ValueError, match="epochs"):
        mlp_probe(X[:10], X[:10, :2], epochs=0)


def test_cli_sr_offset_scores_checkpoints(stub_dataset, tmp_path, capsys):
    ckpt = tmp_path / "sr.pt"
    train_sr(stub_dataset, ckpt, replace(TINY_TRAIN, epochs=1), TINY_MODEL, progress=False, timing=False)
    out = tmp_path / "offset.json"
    assert main(["experiment", "sr-offset", "--sr", str(ckpt), "--data", stub_dataset, "--out", str(out), "--near-mm", "2000", "--mlp"]) == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["state_256"]["rmse_mm"] > 0 and result["state_256"]["mlp_rmse_mm"] > 0 and result["val_frames"] > 0
    assert "MLP probe" in capsys.readouterr().out
    assert main(["experiment", "sr-offset", "--sr", str(tmp_path / "none.pt"), "--data", stub_dataset, "--out", str(out)]) == 2
    assert main(["experiment", "sr-offset", "--sr", str(ckpt), "--data", stub_dataset, "--near-mm", "0"]) == 2


def test_the_yaw_feature_is_the_same_for_yaws_that_look_the_same_and_empty_for_the_dome():
    pose = np.array([0.3, 0.0, np.radians(10.0)])
    np.testing.assert_allclose(yaw_feature(pose, 2), [np.sin(np.radians(20)), np.cos(np.radians(20)), 2], atol=1e-6)
    np.testing.assert_allclose(yaw_feature(pose + [0, 0, np.pi], 2), yaw_feature(pose, 2), atol=1e-6)  # a box turned by π
    assert yaw_feature(pose, 0).tolist() == [0, 0, 0]
    assert np.isnan(yaw_feature(None, 2)).all() and np.isnan(yaw_feature(pose, None)).all()
    rec = EpisodeRecorder(episode_id=0, policy_kind="random", yaw_order=2)
    rec.start(np.zeros((4, 4, 3), np.uint8), {**INFO, "privileged": {"phantom_pose": pose}})
    rec.step([0, 0, 0], 0.0, False, np.zeros((4, 4, 3), np.uint8), INFO)  # an env without a pose
    recorded = rec.arrays()["yaw_feature"]
    assert recorded.shape == (2, 3) and recorded[0, 2] == 2 and np.isnan(recorded[1]).all()


def test_the_yaw_loss_trains_a_readout_skips_the_dome_and_is_refused_without_yaws(stub_dataset, tmp_path, monkeypatch):
    ds = load_dataset(stub_dataset)
    assert (ds.yaw_feature[:, 2] == 2).all()  # the stub's phantom is a box
    cfg = replace(TINY_TRAIN, epochs=3, yaw_weight=1.0, keep_best=False)
    data = prepare([stub_dataset], TINY_MODEL, cfg, progress=False)
    data.ds.yaw_feature[:5] = 0.0  # as on the dome: nothing to see
    head = offset_head(data.ds, SRModel(TINY_MODEL), cfg)
    assert head.targets.shape == (ds.n_frames, 5) and head.weights[:5, 3:].sum() == 0 and head.weights[5:, 3:].min() == 0.5
    assert head.weights[:, :3].sum() == 0  # no offset loss asked for
    report = train_sr(stub_dataset, tmp_path / "sr.pt", cfg, TINY_MODEL, progress=False, timing=False)
    assert report["history"][-1]["train_aux_loss"] < report["history"][0]["train_aux_loss"]
    assert report["yaw_probe"]["val_frames"] > 0 and report["yaw_probe"]["state_256"]["rmse_deg"] >= 0
    assert json.loads((tmp_path / REPORT_NAME).read_text())["train_config"]["yaw_weight"] == 1.0

    import sonobot.representation.dataset as dataset

    real = dataset.read_chunk

    def without_yaws(path):
        arrays = real(path)
        arrays["yaw_feature"][:] = np.nan  # as read from a chunk collected before session 9
        return arrays

    monkeypatch.setattr(dataset, "read_chunk", without_yaws)
    with pytest.raises(ValueError, match="no yaw_feature"):
        train_sr(stub_dataset, tmp_path / "nan.pt", cfg, TINY_MODEL, progress=False, timing=False)
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="yaw_weight"):
            SRTrainConfig(yaw_weight=bad)


def test_the_yaw_probe_measures_degrees_on_the_frames_with_a_visible_yaw():
    rng = np.random.default_rng(1)
    n = 600
    yaw = rng.uniform(-0.35, 0.35, n)
    feature = np.stack([np.sin(2 * yaw), np.cos(2 * yaw), np.full(n, 2.0)], axis=1)
    feature[:60] = 0.0  # dome frames: left out
    good = np.concatenate([np.degrees(yaw)[:, None] + 0.01 * rng.normal(size=(n, 1)), rng.normal(size=(n, 7))], axis=1)
    noise = rng.normal(size=(n, 8))
    data = type("D", (), {"yaw_feature": feature.astype(np.float32), "frame_episode": np.repeat(np.arange(30), 20)})()
    train = data.frame_episode < 22
    sharp, blind = yaw_report(data, good, noise, train), yaw_report(data, noise, noise, train)
    assert sharp["val_frames"] == int((~train).sum()) and sharp["train_frames"] == int(train[60:].sum())
    assert sharp["image_latent"]["rmse_deg"] < 1.0 < 0.5 * sharp["val_yaw_rms_deg"]
    assert blind["state_256"]["rmse_deg"] > 0.8 * blind["val_yaw_rms_deg"]
    data.yaw_feature = np.full_like(data.yaw_feature, np.nan)
    assert yaw_report(data, good, noise, train) is None
