"""Fine-tuning on the stand-in: episodes from the start pose, a checkpoint per episode, a stop, the resume."""

import json

import numpy as np
import pytest

from sonobot.real.capture import SimCameraSource, SimUltrasoundSource
from sonobot.real.control import LoopConfig
from sonobot.real.finetune import finetune
from sonobot.real.recording import read_recording
from sonobot.real.robot import ProtectiveStop
from sonobot.real.standin import StandIn, StandInFaults, stand_in_world
from sonobot.real.ur import URConfig, URRobot
from sonobot.ultrasound import TemplateMatcher
from sonobot.ultrasound.templates import template

CONFIG = LoopConfig(rate_hz=120.0, agent_hz=10.0)


def _finetune(run_dir, episodes, faults=None, resume=False, policy="phantom1"):
    world = stand_in_world(120.0, start_z=0.17)
    try:
        standin = StandIn(world, faults=faults)
        robot = URRobot(URConfig(standin.hostname, rate_hz=120.0), modules=standin.modules())
        matcher = TemplateMatcher(template(world.phantom, normal_force=12.0))
        return finetune(policy, robot, CONFIG, run_dir, episodes=episodes, episode_seconds=0.5, start=robot.read().position,
                        camera=SimCameraSource(world), us=SimUltrasoundSource(world), matcher=matcher, resume=resume)
    finally:
        world.close()


def test_a_stop_mid_run_then_resume(tmp_path):
    run = tmp_path / "ft"
    # episode 1 runs 0-0.5 s of robot time, episode 2 0.93-1.43 s (after the move back); the arm protective-stops in episode 2
    with pytest.raises(ProtectiveStop):
        _finetune(run, 3, StandInFaults(protective_stop_at=1.2))
    assert (run / "checkpoints" / "latest").read_text() == "step_5"  # episode 1 is kept
    assert read_recording(run / "episodes" / "episode_0001.h5").attrs["status"] == "error"
    with pytest.raises(ValueError, match="already holds a fine-tuning run"):
        _finetune(run, 3)
    last = _finetune(run, 3, resume=True)
    assert last.name == "step_15" and json.loads((last / "run.json").read_text())["timesteps"] == 15
    for name in ("episode_0000", "episode_0001_2", "episode_0002"):  # episode 2 again, then 3, each from the start pose
        data = read_recording(run / "episodes" / f"{name}.h5")
        assert data.attrs["status"] == "completed" and data.steps["t"].size == 5
        np.testing.assert_allclose(data.cycles["position"][0], [0.30, 0.0, 0.17], atol=0.002)
    stopped = read_recording(run / "episodes" / "episode_0001.h5")  # the stopped episode's recording is kept
    assert stopped.attrs["status"] == "error" and "ProtectiveStop" in stopped.attrs["error"]
    assert not (run / "episodes" / "episode_0003.h5").exists()  # the auto-reset after the last episode left nothing

    from stable_baselines3 import PPO

    from sonobot.agents.policy import PRETRAINED_DIR, load_policy

    before = PPO.load(PRETRAINED_DIR / "model.zip", device="cpu").policy.parameters()
    after = PPO.load(last / "model.zip", device="cpu").policy.parameters()
    assert max(float((a - b).abs().max().detach()) for a, b in zip(before, after)) > 0  # PPO updated the weights
    load_policy(last)  # a checkpoint `sonobot real run --policy` takes


def test_refusals(tmp_path, capsys):
    from sonobot.cli import main

    assert main(["real", "finetune", "--policy", "phantom1", "--robot-ip", "10.0.0.2", "--camera", "0", "--us-source", "1"]) == 2
    assert "--confirm" in capsys.readouterr().err
    assert main(["real", "finetune", "--policy", "press", "--stand-in", "--camera", "sim", "--us-source", "sim"]) == 2
    assert "nothing to learn" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no checkpoint"):
        _finetune(tmp_path / "none", 1, resume=True)


def test_the_shipped_default_is_refused_before_the_arm_moves(tmp_path):
    with pytest.raises(ValueError, match="critic reads privileged simulator state"):  # us_ppo: trained with an asymmetric critic
        _finetune(tmp_path / "us", 1, policy="us_ppo")
    assert not (tmp_path / "us").exists()
