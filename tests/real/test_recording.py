"""Recordings round-trip: write, read, replay; bad files refused."""

import numpy as np
import pytest

from sonobot.real.recording import FORMAT, Recorder, read_recording, replay


def _write(path, steps=6, status="completed"):
    rec = Recorder(path, {"who": "test"}, camera_size=(16, 16), us_size=(32, 32))
    rng = np.random.default_rng(0)
    for k in range(steps):
        for c in range(4):
            n = 4 * k + c
            rec.cycle(t=n * 0.008, clock=n * 0.008, force=np.array([0.0, 0.0, -0.5 * n]), torque=np.zeros(3), position=np.array([0.3, 0.0, 0.1]),
                      rotation=np.array([np.pi, 0.0, 0.0]), velocity=np.zeros(3), late=n == 5)
        rec.frame("camera", k * 0.032, rng.integers(0, 255, (16, 16, 3), dtype=np.uint8))
        rec.frame("us", k * 0.032, rng.integers(0, 255, (32, 32), dtype=np.uint8))
        rec.step(t=k * 0.032, cycle=4 * k, action=np.array([0.0, 0.0, -12.0]), similarity=0.1 * k)
        if k == 2:
            rec.flush()
    rec.close(status, "" if status == "completed" else "SafetyStop: boom")
    return rec


def test_round_trip(tmp_path):
    _write(tmp_path / "r.h5")
    data = read_recording(tmp_path / "r.h5")
    assert data.attrs["format"] == FORMAT and data.attrs["status"] == "completed" and data.attrs["meta"] == {"who": "test"}
    assert data.cycles["force"].shape == (24, 3) and data.cycles["force"][10, 2] == -5.0
    assert data.cycles["late"].sum() == 1 and data.cycles["late"][5]
    assert data.steps["cycle"].tolist() == [0, 4, 8, 12, 16, 20]
    assert data.camera["frames"].shape == (6, 16, 16, 3) and data.us["frames"].dtype == np.uint8
    again = np.random.default_rng(0)
    first_camera = again.integers(0, 255, (16, 16, 3), dtype=np.uint8)
    np.testing.assert_array_equal(data.camera["frames"][0], first_camera)


def test_replay_writes_a_video_with_the_force_trace(tmp_path):
    import imageio.v2 as imageio

    _write(tmp_path / "r.h5")
    n = replay(tmp_path / "r.h5", tmp_path / "r.gif")
    frames = imageio.mimread(tmp_path / "r.gif")
    assert n == 6 and len(frames) == 6
    assert frames[0].shape[:2] == (16, 48)  # camera | US | force, each 16 px
    assert replay(tmp_path / "r.h5", tmp_path / "r.mp4") == 6 and (tmp_path / "r.mp4").stat().st_size > 0


def test_an_error_is_kept_and_a_context_manager_closes_on_exceptions(tmp_path):
    _write(tmp_path / "e.h5", status="error")
    assert read_recording(tmp_path / "e.h5").attrs["error"] == "SafetyStop: boom"
    with pytest.raises(RuntimeError):
        with Recorder(tmp_path / "c.h5", {}) as rec:
            rec.cycle(t=0.0, clock=0.0, force=np.zeros(3), torque=np.zeros(3), position=np.zeros(3), rotation=np.zeros(3), velocity=np.zeros(3), late=False)
            raise RuntimeError("crash")
    data = read_recording(tmp_path / "c.h5")
    assert data.attrs["status"] == "error" and "crash" in data.attrs["error"] and data.cycles["t"].size == 1


def test_an_existing_recording_is_never_replaced(tmp_path):
    from sonobot.real.recording import free_path

    _write(tmp_path / "r.h5")
    with pytest.raises(ValueError, match="exists: refusing to replace it"):
        Recorder(tmp_path / "r.h5", {})
    assert free_path(tmp_path / "r.h5") == tmp_path / "r_2.h5"
    Recorder(tmp_path / "r_2.h5", {}).close()
    assert free_path(tmp_path / "r.h5") == tmp_path / "r_3.h5"
    assert read_recording(tmp_path / "r.h5").cycles["t"].size == 24  # untouched


def test_bad_files_and_streams_are_refused(tmp_path):
    import h5py

    with pytest.raises(ValueError, match="could not be opened"):
        read_recording(tmp_path / "missing.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(ValueError, match="is not a sonobot-real-recording"):
        read_recording(tmp_path / "other.h5")
    rec = Recorder(tmp_path / "n.h5", {})
    with pytest.raises(ValueError, match="no 'camera' stream"):
        rec.frame("camera", 0.0, np.zeros((4, 4, 3), np.uint8))
    rec.close()
    with pytest.raises(ValueError, match="no agent steps"):
        replay(tmp_path / "n.h5", tmp_path / "n.gif")
