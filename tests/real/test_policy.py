"""A sim-trained policy on real observations: the same wrappers, the same action; on the stand-in from the CLI."""

import numpy as np
import pytest

from sonobot.cli import main
from sonobot.real.loop import Observation
from sonobot.real.policy import CheckpointPolicy, _base


@pytest.fixture(scope="module")
def shipped():
    policy = CheckpointPolicy("phantom1")
    yield policy
    policy.close()


def test_a_camera_frame_gets_the_action_the_simulator_would_give(shipped):
    env = shipped.policy.make_env()
    try:
        for seed in (3, 4):
            x, info = env.reset(seed=seed)
            frame = _base(env)[1].unwrapped._frame
            want = shipped.policy.act(x, info) * shipped.action_bound
            shipped.reset()
            got = shipped.act(Observation(0.0, frame, None, float("nan"), info["contact_force"], info["probe_position"]))
            np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6)
    finally:
        env.close()
    assert shipped.image_size == 128 and shipped.action_mode == "force" and shipped.agent_hz == 10.0


def test_wrong_frames_are_refused(shipped):
    with pytest.raises(ValueError, match="needs camera frames"):
        shipped.act(Observation(0.0, None, None, 0.0, np.zeros(3), np.zeros(3)))
    with pytest.raises(ValueError, match="must be 128x128 RGB"):
        shipped.act(Observation(0.0, np.zeros((64, 64, 3), np.uint8), None, 0.0, np.zeros(3), np.zeros(3)))


def test_the_shipped_policy_runs_on_the_stand_in(tmp_path, capsys):
    from sonobot.real.recording import read_recording

    assert main(["real", "run", "--stand-in", "--policy", "phantom1", "--camera", "none"]) == 2
    assert "give --camera" in capsys.readouterr().err
    assert main(["real", "run", "--stand-in", "--policy", "phantom1", "--camera", "sim"]) == 2
    assert "pick a --rate-hz" in capsys.readouterr().err  # 10 Hz does not divide 125 Hz
    code = main(["real", "run", "--stand-in", "--policy", "phantom1", "--camera", "sim", "--us-source", "sim", "--rate-hz", "120",
                 "--seconds", "1.5", "--out", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    data = read_recording(tmp_path / "episode.h5")
    actions = data.steps["action"]
    assert data.camera["frames"].shape == (15, 128, 128, 3) and len(actions) == 15
    assert np.isfinite(actions).all() and np.abs(actions).max() <= 15.0 and np.ptp(actions, axis=0).max() > 0


def test_a_policy_that_reads_the_us_image_gets_the_us_frames(tmp_path, capsys):
    assert main(["real", "run", "--stand-in", "--policy", "us_ppo", "--camera", "sim", "--rate-hz", "120"]) == 2
    assert "reads the US image: give --us-source" in capsys.readouterr().err  # refused before the arm is opened
    code = main(["real", "run", "--stand-in", "--policy", "us_ppo", "--camera", "sim", "--us-source", "sim", "--rate-hz", "120",
                 "--seconds", "1", "--out", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    policy = CheckpointPolicy("us_ppo")
    assert policy.us_shape == (128, 128) and CheckpointPolicy("phantom1").us_shape is None
    frame = np.full((128, 128), 50, np.uint8)
    assert not policy._us_frame(None).any()  # black before the first frame
    assert (policy._us_frame(frame) == frame).all() and (policy._us_frame(None) == frame).all()  # a missing frame: the last one
    policy.reset()
    assert not policy._us_frame(None).any()  # a new episode starts without one
    with pytest.raises(ValueError, match="128x128 gray"):
        policy._us_frame(np.zeros((64, 64), np.uint8))
    policy.close()
