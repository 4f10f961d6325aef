"""Collection: format, pairing of I_t / I_{t+1}, determinism, resume after interruption."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sonobot.representation.collect import collect, episode_rngs, run_episode
from sonobot.representation.dataset import CHUNK_KEYS, MANIFEST, chunk_name, load_dataset, read_chunk
from sonobot.representation.policies import draw_kind, parse_mix

from .conftest import STUB_COLLECT
from .stub_env import CrashAfter, StubCameraEnv, make_stub_env


def assert_same_dataset(dir_a, dir_b) -> None:
    a, b = load_dataset(dir_a), load_dataset(dir_b)
    for key in ("frames", "frame_episode", "force", "us_similarity", "t_frame", "reward", "action", "episode_policy"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)


def test_dataset_layout_and_pairs(stub_dataset):
    ds = load_dataset(stub_dataset)
    steps = STUB_COLLECT.env_options["max_steps"]
    assert ds.n_transitions == STUB_COLLECT.episodes * steps
    assert ds.n_frames == STUB_COLLECT.episodes * (steps + 1)  # each frame stored once
    assert ds.frames.dtype == np.uint8 and ds.frames.shape[1:] == (32, 32, 3)
    np.testing.assert_array_equal(ds.frame_episode[ds.t_frame], ds.frame_episode[ds.t_frame + 1])
    np.testing.assert_array_equal(ds.frame_step[ds.t_frame + 1], ds.frame_step[ds.t_frame] + 1)
    assert sorted(ds.episode_id.tolist()) == list(range(STUB_COLLECT.episodes))
    assert set(ds.episode_policy) <= set(STUB_COLLECT.policy_mix) and len(set(ds.episode_policy)) > 1
    assert np.abs(ds.action).max() <= 15.0
    assert ds.us_state().shape == (ds.n_frames, 2)
    manifest = json.loads((Path(stub_dataset) / MANIFEST).read_text())
    assert manifest["complete"] and len(manifest["chunks"]) == STUB_COLLECT.n_chunks


def test_frames_follow_the_env_step_by_step():
    """I_{t+1} is the observation the env returned for the action stored at t."""
    cfg = replace(STUB_COLLECT, policy_mix={"random": 1.0})
    env = StubCameraEnv(32, 8)
    arrays = run_episode(env, cfg, episode=3)
    seed, rng = episode_rngs(cfg, 3)
    obs, _ = env.reset(seed=seed)
    np.testing.assert_array_equal(arrays["frames"][0], obs)
    for t, action in enumerate(arrays["action"]):
        obs, reward, *_ = env.step(action)
        np.testing.assert_array_equal(arrays["frames"][arrays["t_frame"][t] + 1], obs)
        assert arrays["reward"][t] == pytest.approx(reward)


def test_resume_after_interruption_gives_the_same_dataset(tmp_path, stub_dataset):
    out = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        collect(STUB_COLLECT, out, env_factory=CrashAfter(2), progress=False)
    manifest = json.loads((out / MANIFEST).read_text())
    assert sorted(manifest["chunks"]) == ["0", "1"] and not manifest["complete"]
    before = {c: (out / chunk_name(c)).stat().st_mtime_ns for c in (0, 1)}
    factory = CrashAfter(STUB_COLLECT.n_chunks - 2)  # fails if asked for a chunk already written
    collect(STUB_COLLECT, out, env_factory=factory, progress=False)
    assert factory.left == 0
    assert {c: (out / chunk_name(c)).stat().st_mtime_ns for c in (0, 1)} == before  # not rewritten
    assert_same_dataset(out, stub_dataset)


def test_resume_finds_a_chunk_missing_from_the_manifest_and_redoes_a_damaged_one(tmp_path, stub_dataset):
    out = tmp_path / "d"
    collect(STUB_COLLECT, out, env_factory=make_stub_env, progress=False)
    manifest = json.loads((out / MANIFEST).read_text())
    del manifest["chunks"]["1"]  # written, but the run stopped before recording it
    (out / MANIFEST).write_text(json.dumps(manifest))
    (out / chunk_name(2)).write_bytes(b"garbage")  # damaged
    factory = CrashAfter(1)
    collect(STUB_COLLECT, out, env_factory=factory, progress=False)
    assert factory.left == 0  # only chunk 2 was collected again
    assert_same_dataset(out, stub_dataset)


def test_resume_refuses_other_settings_and_may_grow(tmp_path):
    out = tmp_path / "d"
    cfg = replace(STUB_COLLECT, episodes=4)
    collect(cfg, out, env_factory=make_stub_env, progress=False)
    with pytest.raises(ValueError, match="seed: 0 there, 1 now"):
        collect(replace(cfg, seed=1), out, env_factory=make_stub_env, progress=False)
    factory = CrashAfter(1)
    collect(replace(cfg, episodes=6), out, env_factory=factory, progress=False)
    assert factory.left == 0 and len(load_dataset(out).episode_id) == 6


def test_workers_give_the_same_dataset(tmp_path, stub_dataset):
    collect(STUB_COLLECT, tmp_path / "w2", workers=2, env_factory=make_stub_env, progress=False)
    assert_same_dataset(tmp_path / "w2", stub_dataset)


def test_read_chunk_refuses_damage(tmp_path, stub_dataset):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="bad.npz: not a readable"):
        read_chunk(bad)
    arrays = read_chunk(Path(stub_dataset) / chunk_name(0))
    np.savez(tmp_path / "short.npz", **{k: arrays[k] for k in CHUNK_KEYS if k != "reward"})
    with pytest.raises(ValueError, match=r"short.npz: .*lacks array\(s\) \['reward'\]"):
        read_chunk(tmp_path / "short.npz")


def test_policy_mix_parsing_and_draws():
    assert parse_mix("random=1,privileged=3") == {"random": 1.0, "privileged": 3.0}
    for bad in ("random", "random=-1", "nosuch=1", ""):
        with pytest.raises(ValueError):
            parse_mix(bad)
    rng = np.random.default_rng(0)
    kinds = [draw_kind({"random": 1.0, "privileged": 3.0}, rng) for _ in range(400)]
    assert 0.65 < kinds.count("privileged") / 400 < 0.85


def test_recorder_keeps_the_safety_penalty_apart():
    from sonobot.representation.dataset import EpisodeRecorder, SRDataset, concat_parts

    info = {"contact_force": [0, 0, -25.0], "normal_force": 25.0, "in_contact": True, "us_coupled": True, "us_similarity": 0.1}
    frame = np.zeros((4, 4, 3), np.uint8)
    rec = EpisodeRecorder(episode_id=7, policy_kind="press")
    rec.start(frame, info)
    rec.step([0, 0, -15], 1.0, False, frame, info)
    rec.step([0, 0, -15], -49.0, True, frame, {**info, "privileged": {"reward_terms": {"safety": -50.0, "us": 0.5}}})
    arrays = rec.arrays()
    np.testing.assert_array_equal(arrays["reward_safety"], [0.0, -50.0])
    assert arrays["frames"].shape == (3, 4, 4, 3) and arrays["terminated"].tolist() == [False, True]
    ds = SRDataset(image_shape=(4, 4, 3), **concat_parts([arrays]))
    np.testing.assert_array_equal(ds.reward_target("dense"), [1.0, 1.0])
    np.testing.assert_array_equal(ds.reward_target("full"), [1.0, -49.0])
    with pytest.raises(ValueError, match=r"lacks key\(s\) \['us_similarity'\]"):
        rec.step([0, 0, 0], 0.0, False, frame, {k: v for k, v in info.items() if k != "us_similarity"})


def test_collect_draws_the_domain_randomisation_it_is_given_and_resumes_only_with_it(tmp_path):
    import argparse

    from sonobot.representation.collect import add_arguments, config_from_args

    parser = argparse.ArgumentParser()
    add_arguments(parser)

    def cfg(*more):
        return config_from_args(parser.parse_args(["--out", str(tmp_path / "d"), "--image-size", "32", "--max-episode-seconds", "0.5",
                                                   "--randomise", "camera_eye_m=0.1", *more]))

    first = cfg("--episodes", "1", "--randomise", "friction_range=[0.1, 0.3]")
    assert first.env_options["randomisation"]["camera_eye_m"] == 0.1 and first.env_options["randomisation"]["friction_range"] == [0.1, 0.3]
    collect(first, tmp_path / "d", progress=False)
    manifest = json.loads((tmp_path / "d" / MANIFEST).read_text())
    assert "camera_eye_m" in json.dumps(manifest)  # the dataset says how its worlds were drawn
    collect(cfg("--episodes", "2", "--randomise", "friction_range=[0.1, 0.3]"), tmp_path / "d", progress=False)  # grows
    assert len(load_dataset(tmp_path / "d").episode_id) == 2
    with pytest.raises(ValueError, match="randomisation"):
        collect(cfg("--episodes", "3"), tmp_path / "d", progress=False)  # other draws: refused, nothing added
    assert len(load_dataset(tmp_path / "d").episode_id) == 2
    with pytest.raises(ValueError, match="camera_eye_m"):
        cfg("--randomise", "camera_eye_m=0.9")  # beyond its limit, before anything runs
