"""``sonobot train --engine rllib`` on a local Ray of 2 CPUs: train, export to the SB3 checkpoint
format, evaluate (serially and on Ray workers); the exported policy acts as the RLlib module."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ray_fixtures import NEEDS_RAY, local_ray  # noqa: F401 (a fixture)
from sonobot.agents.train import PPOConfig, TrainConfig

ray = pytest.importorskip("ray", reason=NEEDS_RAY)
pytest.importorskip("ray.rllib", reason=NEEDS_RAY)

ENV = {"image_size": 64, "max_episode_seconds": 2.0}


def tiny_config(sr_checkpoint, run_dir, **changes) -> TrainConfig:
    return TrainConfig(pipeline="ours", steps=32, seed=3, run_dir=str(run_dir), sr_checkpoint=str(sr_checkpoint), checkpoint_every=32,
                       env_options=dict(ENV), ppo=PPOConfig(n_steps=32, batch_size=16, n_epochs=2, log_std_init=-0.7), **changes)


def test_train_export_and_evaluate_round_trip(local_ray, sr_checkpoint, tmp_path, capsys):
    from sonobot.agents.policy import TrainedPolicy
    from sonobot.cli import main

    run = tmp_path / "run"
    assert main(["train", "--engine", "rllib", "--pipeline", "ours", "--sr", str(sr_checkpoint), "--run-dir", str(run),
                 "--steps", "32", "--n-steps", "32", "--batch-size", "32", "--checkpoint-every", "32", "--seed", "5",
                 "--env-runners", "1", "--image-size", "64", "--max-episode-seconds", "2"]) == 0
    assert json.loads((run / "rllib_state" / "sonobot.json").read_text())["timesteps"] == 32
    with (run / "progress.csv").open("a") as fh:  # a row the stopped segment wrote past its last state: dropped on resume
        fh.write("48,1.0,48,9.0\n")
    # the resume restores the state and continues to --steps with the run's own settings (1 env runner, not the default 2)
    assert main(["train", "--engine", "rllib", "--run-dir", str(run), "--resume", "--steps", "64"]) == 0
    ckpts = sorted(p.name for p in (run / "checkpoints").iterdir() if p.is_dir())
    assert ckpts == ["step_32", "step_64"] and (run / "checkpoints" / "latest").read_text() == "step_64"
    assert {"model.zip", "vecnormalize.pkl", "run.json", "sr.pt"} <= {p.name for p in (run / "checkpoints" / "step_64").iterdir()}
    assert json.loads((run / "rllib.json").read_text())["env_runners"] == 1
    rows = (run / "progress.csv").read_text().splitlines()
    # each update once; the step count carried on from the state (a fresh start would log 32 twice)
    assert [r.split(",")[0] for r in rows] == ["timesteps", "32", "64"], rows
    assert float(rows[2].split(",")[3]) >= float(rows[1].split(",")[3])  # wall time over both segments
    assert json.loads((run / "rllib_state" / "sonobot.json").read_text())["timesteps"] == 64 and not (run / "rllib_state.partial").exists()
    before, policy = TrainedPolicy(run / "checkpoints" / "step_32"), TrainedPolicy(run / "checkpoints" / "step_64")
    obs = np.zeros(policy.model.observation_space.shape, np.float32)
    assert not np.allclose(before.predict(obs), policy.predict(obs))  # the resumed segment updated the policy
    assert policy.config.seed == 5 and policy.config.envs == 1 and policy.model.num_timesteps == 64
    # the filter's statistics after 64 steps, from the remote sampler: not the empty ones of the driver's
    assert policy.norm_obs and np.all(policy.obs_rms.var > 0) and np.any(policy.obs_rms.mean != 0)
    capsys.readouterr()
    out = {}
    for workers in ("1", "2"):
        path = tmp_path / f"eval_{workers}.json"
        assert main(["evaluate", "--policy", str(run / "checkpoints" / "step_64"), "--episodes", "3", "--seed", "20",
                     "--workers", workers, "--json", str(path)]) == 0
        out[workers] = {k: v for k, v in json.loads(path.read_text()).items() if k != "machine"}
    assert out["1"] == out["2"] and out["1"]["episodes"] == 3


@pytest.fixture(scope="module")
def trained_algo(local_ray, sr_checkpoint, tmp_path_factory):
    """An RLlib PPO after one update, sampling in the driver, and the run dir it exports to."""
    from ray.tune.registry import register_env

    from sonobot.agents.rllib import ENV_NAME, RLlibConfig, _set_log_std, algorithm_config, make_rllib_env

    run = tmp_path_factory.mktemp("rllib") / "run"
    run.mkdir()
    shutil.copy2(sr_checkpoint, run / "sr.pt")
    cfg = tiny_config(run / "sr.pt", run)
    register_env(ENV_NAME, make_rllib_env)
    algo = algorithm_config(cfg, RLlibConfig(env_runners=0), str(run / "sr.pt")).build_algo()
    _set_log_std(algo, cfg.ppo.log_std_init)
    weights = algo.learner_group.get_weights()["default_policy"]
    assert np.allclose(np.asarray(weights["pi.log_std"]), -0.7)  # PPOConfig.log_std_init reached the module
    algo.train()
    yield algo, cfg
    algo.stop()


def test_the_exported_policy_acts_as_the_rllib_module(trained_algo, tmp_path):
    import torch

    from sonobot.agents.policy import TrainedPolicy
    from sonobot.agents.rllib import _spaces, export_checkpoint, filter_statistics

    algo, cfg = trained_algo
    spaces = _spaces(cfg, cfg.sr_checkpoint)
    ckpt = export_checkpoint(algo, cfg, Path(cfg.run_dir), 32, spaces)
    policy = TrainedPolicy(ckpt)
    mean, std, clip = filter_statistics(algo)
    assert np.any(std > 0)  # the filter saw the update's observations
    module = algo.get_module()
    rng = np.random.default_rng(0)
    obs = (mean + rng.normal(size=(16, mean.size)) * (3 * std + 0.1)).astype(np.float32)  # some beyond the clip
    normalized = np.clip((obs - mean) / (std + 1e-8), -clip, clip).astype(np.float32)
    with torch.no_grad():
        inputs = module.forward_inference({"obs": torch.as_tensor(normalized)})["action_dist_inputs"].numpy()
    ours = np.clip(inputs[:, : spaces[1].shape[0]], -1.0, 1.0)  # the Gaussian's mean, within the action bounds
    theirs = np.stack([policy.predict(o) for o in obs])
    assert np.allclose(ours, theirs, atol=1e-5), np.abs(ours - theirs).max()
    assert not np.allclose(theirs, theirs[0])  # the actions depend on the observation


@pytest.mark.parametrize("change, what", [({"pipeline": "p1", "sr_checkpoint": None}, "p1"),
                                          ({"ppo": PPOConfig(target_kl=0.01)}, "--target-kl"),
                                          ({"env_variants": ({"motion": "moving"},)}, "--env-variant"),
                                          ({"ppo": PPOConfig(asymmetric_critic=True)}, "asymmetric_critic"),
                                          ({"success_bonus": 5.0}, "success_bonus")])
def test_unsupported_options_are_refused_by_name(change, what, sr_checkpoint, tmp_path):
    from sonobot.agents.rllib import check_supported

    with pytest.raises(ValueError, match=what):
        check_supported(replace(tiny_config(sr_checkpoint, tmp_path), **change))


def test_a_resume_without_the_saved_state_is_refused_by_name_before_ray_starts(sr_checkpoint, tmp_path):
    from sonobot.agents.rllib import RLlibConfig, train_rllib

    run = tmp_path / "run"
    (run / "checkpoints" / "step_32").mkdir(parents=True)  # exports, but no rllib_state: stopped before it, or an older sonobot
    with pytest.raises(ValueError, match="rllib_state"):
        train_rllib(tiny_config(sr_checkpoint, run), RLlibConfig(env_runners=1), resume=True)
    with pytest.raises(ValueError, match="--resume to continue it"):
        train_rllib(tiny_config(sr_checkpoint, run), RLlibConfig(env_runners=1))
