"""The demonstration anchor (ppo.anchor_coef, sonobot.agents.asymmetric): the privileged controller's
label travels beside the critic's part in training only, and the fit after each rollout pulls the actor's
mean towards it, seeded: the same seed, the same policy."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from sonobot.agents.asymmetric import EXPERT_KEY, ExpertLabel, PrivilegedCritic
from sonobot.agents.pipelines import FORCE_SCALE, make_env
from sonobot.baselines.scripted import PrivilegedController, ScriptedConfig
from sonobot.cli import main

SMALL = {"image_size": 64, "max_episode_seconds": 1.0}
TINY = ["train", "--pipeline", "p3", "--n-steps", "32", "--batch-size", "16", "--checkpoint-every", "32", "--image-size", "64",
        "--max-episode-seconds", "1", "--envs", "1", "--seed", "3", "--set", "ppo.asymmetric_critic=true"]


def test_the_label_is_the_privileged_controllers_action_beside_the_unchanged_parts(sr_checkpoint):
    expert = ScriptedConfig(press_force=12.0)
    plain = PrivilegedCritic(make_env("p3", SMALL, str(sr_checkpoint)), max_steps=10)
    labelled = ExpertLabel(PrivilegedCritic(make_env("p3", SMALL, str(sr_checkpoint)), max_steps=10), expert, FORCE_SCALE)
    try:
        a, info = plain.reset(seed=7)
        b, _ = labelled.reset(seed=7)
        assert set(b) == {"actor", "privileged", EXPERT_KEY} and labelled.observation_space[EXPERT_KEY].contains(b[EXPERT_KEY])
        ctrl = PrivilegedController(config=expert)
        for _ in range(4):
            np.testing.assert_array_equal(a["actor"], b["actor"])
            np.testing.assert_array_equal(a["privileged"], b["privileged"])
            np.testing.assert_allclose(b[EXPERT_KEY], np.clip(ctrl.act(info) / FORCE_SCALE, -1, 1), atol=1e-6)
            a, _, _, _, info = plain.step(b[EXPERT_KEY])  # the label drives both
            b, *_ = labelled.step(b[EXPERT_KEY])
        assert np.abs(b[EXPERT_KEY]).max() > 0  # it moves the probe, not a zero placeholder
    finally:
        plain.close()
        labelled.close()


def _rows(run):
    with open(run / "progress.csv") as fh:
        return [r for r in csv.DictReader(fh) if r.get("train/anchor_mse")]


def _watch_update_start(monkeypatch) -> list[float]:
    """Wraps PPO.train: before each update, how far (max |log p|) the policy has moved from the one
    that collected the rollout on the rollout's own actions; the list of those distances."""
    import torch as th
    from stable_baselines3 import PPO

    moved, train = [], PPO.train

    def watched(self):
        buf = self.rollout_buffer
        collected = buf.log_probs.reshape(-1)
        obs = {k: th.as_tensor(v.reshape(-1, *v.shape[2:])) for k, v in buf.observations.items()}
        with th.no_grad():
            _, logp, _ = self.policy.evaluate_actions(obs, th.as_tensor(buf.actions.reshape(len(collected), -1)))
        moved.append(float(np.abs(logp.numpy() - collected).max()))
        return train(self)

    monkeypatch.setattr(PPO, "train", watched)
    return moved


def test_the_anchor_pulls_the_actor_to_the_labels_same_seed_same_policy_and_resumes(tmp_path, sr_checkpoint, monkeypatch):
    from stable_baselines3 import PPO

    moved = _watch_update_start(monkeypatch)
    anchored = [*TINY, "--sr", str(sr_checkpoint), "--set", "ppo.anchor_coef=1.0", "--set", "ppo.anchor_epochs=4",
                "--set", "ppo.learning_rate=1e-3"]
    one, two, plain = tmp_path / "one", tmp_path / "two", tmp_path / "plain"
    for run in (one, two):
        assert main([*anchored, "--run-dir", str(run), "--steps", "64"]) == 0
    assert main([*TINY, "--sr", str(sr_checkpoint), "--set", "ppo.learning_rate=1e-3", "--run-dir", str(plain), "--steps", "64"]) == 0
    rows = _rows(one)
    assert len(rows) == 2 and not _rows(plain)  # the fit after the first update, and the last one's at the end
    # each PPO update starts from the policy that collected its rollout (a fit before it would stop it at target_kl)
    assert len(moved) == 6 and max(moved) < 1e-4
    for r in rows:  # each fit lowered the error to the labels of its own rollout
        assert float(r["train/anchor_mse_after"]) < float(r["train/anchor_mse"])
    a, b, c = (PPO.load(run / "checkpoints" / "step_64" / "model.zip", device="cpu").policy.state_dict() for run in (one, two, plain))
    assert all(np.array_equal(a[k].numpy(), b[k].numpy()) for k in a)  # same seed, same policy
    assert not all(np.array_equal(a[k].numpy(), c[k].numpy()) for k in a)  # the anchor changed it
    # a resumed run fits on: one more rollout, one more row
    assert main(["train", "--run-dir", str(one), "--resume", "--steps", "96"]) == 0
    assert len(_rows(one)) == 3
    # test time: the plain stack, neither the privileged part nor the labels
    from gymnasium import spaces

    from sonobot.agents.policy import TrainedPolicy
    from sonobot.evaluation import evaluate

    policy = TrainedPolicy(one / "checkpoints" / "step_96")
    env = policy.make_env(terminate_on_success=True)
    try:
        assert isinstance(env.observation_space, spaces.Box)
        assert evaluate(env, policy.act, 1, 1000, progress=False)[0]["episodes"] == 1
    finally:
        env.close()


def test_the_anchor_is_refused_without_the_asymmetric_critic(tmp_path, sr_checkpoint, capsys):
    plain = [a for a in TINY if a != "ppo.asymmetric_critic=true"]
    plain = plain[:-1]  # and its --set
    assert main([*plain, "--sr", str(sr_checkpoint), "--run-dir", str(tmp_path / "r"), "--steps", "32", "--set", "ppo.anchor_coef=1"]) == 2
    assert "anchor_coef needs asymmetric_critic" in capsys.readouterr().err
    with pytest.raises(ValueError, match="ExpertLabel wraps a PrivilegedCritic"):
        ExpertLabel(make_env("p3", SMALL, str(sr_checkpoint)), ScriptedConfig(), FORCE_SCALE)
