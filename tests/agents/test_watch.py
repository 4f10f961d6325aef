"""The watch callback: the progress bar's figures, evaluations logged to TensorBoard with a video,
and the run folder each evaluation leaves for ``sonobot report``."""

import json

import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sonobot.agents.pipelines import make_env
from sonobot.agents.watch import WatchCallback, WatchConfig

OPTIONS = {"image_size": 64, "max_episode_seconds": 1.0}


def _events(folder):
    """{tag: [summary values]} of the TensorBoard event files under `folder`."""
    from tensorboard.backend.event_processing.event_file_loader import RawEventFileLoader
    from tensorboard.compat.proto.event_pb2 import Event

    tags = {}
    for path in folder.rglob("events.out.tfevents.*"):
        for raw in RawEventFileLoader(str(path)).Load():  # as written (the other loaders convert images to tensors)
            for value in Event.FromString(raw).summary.value:
                tags.setdefault(value.tag, []).append(value)
    return tags


def test_training_shows_progress_and_logs_evaluations_with_a_video(tmp_path, sr_checkpoint, capsys):
    def env():
        return make_env("ours", OPTIONS, str(sr_checkpoint))

    venv = VecNormalize(DummyVecEnv([lambda: Monitor(env(), info_keywords=("episode_success", "episode_force_mean"))]))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu", policy_kwargs={"net_arch": [16]})
    model.set_logger(configure(str(tmp_path), ["csv", "tensorboard"]))
    watch = WatchCallback(WatchConfig(eval_every=16, eval_episodes=1, eval_seed=7), make_eval_env=env, run_dir=tmp_path)
    model.learn(32, callback=watch)
    venv.close()
    assert [e["timesteps"] for e in watch.evaluations] == [16, 32]
    assert len(watch.successes) == 3  # 1 s episodes at 10 Hz: three ended in 32 steps
    err = capsys.readouterr().err
    assert "steps/s" in err and "success 0%" in err and "(last 3 episodes)" in err
    tags = _events(tmp_path)
    assert len(tags["eval/success_rate"]) == 2 and "eval/efficiency" not in tags  # no success: no efficiency to log
    video = tags["eval/video"][0].image
    assert video.encoded_image_string[:6] == b"GIF89a" and (video.width, video.height) == (640, 360)
    run = tmp_path / "eval" / "step_16"
    assert (run / "episode_0.mp4").stat().st_size > 10_000
    summary = json.loads((run / "summary.json").read_text())
    assert summary["episodes"] == 1 and summary["timesteps"] == 16 and summary["label"] == "policy alone"
    import csv

    rows = [r for r in csv.DictReader((tmp_path / "progress.csv").open()) if r.get("eval/success_rate")]
    assert [int(r["time/total_timesteps"]) for r in rows] == [16, 32]  # each evaluation's row says its steps (a resume trims by them)


def test_an_evaluation_that_images_logs_its_efficiency_and_force(tmp_path):
    """The privileged controller in place of the policy: it images, so every figure is logged."""
    import gymnasium as gym
    import numpy as np

    from sonobot.baselines.scripted import PrivilegedController

    class Privileged(WatchCallback):
        def act(self, obs, info=None):
            if info["time_s"] == 0.0:
                self.ctrl = PrivilegedController(self._env.unwrapped, rng=np.random.default_rng(0))
            return self.ctrl.act(info)

    def env():
        return gym.make("sonobot/UltrasoundScan-v0", image_size=64, max_episode_seconds=8.0, terminate_on_success=True)

    model = PPO("MlpPolicy", DummyVecEnv([lambda: gym.make("Pendulum-v1")]), n_steps=16, batch_size=16, device="cpu")
    model.set_logger(configure(str(tmp_path), ["csv"]))
    watch = Privileged(WatchConfig(eval_every=16, eval_episodes=1, video=False), make_eval_env=env)
    watch.init_callback(model)
    summary = watch.run_evaluation()
    watch.on_training_end()  # closes its env
    logged = (tmp_path / "progress.csv").read_text().splitlines()
    row = dict(zip(logged[0].split(","), logged[1].split(",")))
    assert summary["success_rate"] == 1.0 and float(row["eval/success_rate"]) == 1.0
    assert float(row["eval/efficiency"]) == pytest.approx(summary["efficiency_mean"]) and 0.5 < summary["efficiency_mean"] <= 1.0
    assert float(row["eval/force_mean_n"]) == pytest.approx(summary["force_mean"]) and 3.0 < summary["force_mean"] < 18.0


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="eval_episodes must be a whole number >= 1"):
        WatchConfig(eval_episodes=0)
    with pytest.raises(ValueError, match="give make_eval_env"):
        WatchCallback(WatchConfig(eval_every=100))
