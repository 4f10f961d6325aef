"""The warm start's held-out episodes (BCConfig.val_fraction): which rows are held out, the fit that
keeps its best held-out epoch, and the per-round figures of a tiny warm start."""

import json

import numpy as np
import pytest

from sonobot.agents.bc import BCConfig, Rollout, _fit, _mse, held_out_rows


def _rollout(episode_lengths):
    episode = np.concatenate([np.full(n, k) for k, n in enumerate(episode_lengths)])
    n = len(episode)
    return Rollout(np.zeros((n, 2), np.float32), np.zeros((n, 3), np.float32), np.zeros(n, np.float32), np.ones(n, bool),
                   [1.0] * len(episode_lengths), episode)


def test_held_out_rows_are_whole_episodes_drawn_with_the_seed():
    ro = _rollout([5, 7, 3, 9, 4, 6, 2, 8, 5, 5])
    held = held_out_rows(ro, 0.2, seed=3)
    episodes = set(ro.episode[held])
    assert len(episodes) == 2  # 20% of 10 episodes
    assert all(held[ro.episode == e].all() for e in episodes)  # whole episodes, every row of each
    assert np.array_equal(held, held_out_rows(ro, 0.2, seed=3))  # the same on a resume
    assert any(not np.array_equal(held, held_out_rows(ro, 0.2, seed=s)) for s in range(4, 10))
    assert not held_out_rows(ro, 0.0, seed=3).any()
    assert held_out_rows(ro, 0.01, seed=3).sum() > 0  # at least one episode
    assert not held_out_rows(_rollout([6]), 0.5, seed=0).any()  # one episode: nothing to hold out
    assert held_out_rows(_rollout([4, 4]), 0.9, seed=0).sum() == 4  # never every episode


def test_val_fraction_is_checked():
    assert BCConfig(val_fraction=0.2).val_fraction == 0.2
    for bad in (-0.1, 1.0, float("nan"), True):
        with pytest.raises(ValueError, match="val_fraction"):
            BCConfig(val_fraction=bad)


def test_a_fit_with_held_out_data_keeps_the_epoch_that_predicts_them_best():
    """Held-out labels that contradict the fitted ones: the held-out MSE grows as the fit goes
    on, so the best epoch is an early one, and its weights are what the fit leaves."""
    import torch

    rng = np.random.default_rng(0)
    x = rng.normal(size=(256, 4)).astype(np.float32)
    w = rng.normal(size=(4, 2)).astype(np.float32)
    net = torch.nn.Linear(4, 2)
    torch.nn.init.zeros_(net.weight), torch.nn.init.zeros_(net.bias)
    cfg = BCConfig(epochs=12, batch_size=32, learning_rate=0.05)
    xv, yv = x[:64], -(x[:64] @ w)
    last, best, epoch = _fit(list(net.parameters()), net, x, x @ w, cfg, seed=0, val=(xv, yv))
    assert 1 <= epoch < cfg.epochs
    assert _mse(net, torch.as_tensor(xv), torch.as_tensor(yv)) == pytest.approx(best, rel=1e-6)  # the kept weights
    plain = torch.nn.Linear(4, 2)
    plain.load_state_dict({k: torch.zeros_like(v) for k, v in net.state_dict().items()})
    loss = _fit(list(plain.parameters()), plain, x, x @ w, cfg, seed=0)  # without held-out data: the last epoch's
    assert isinstance(loss, float) and _mse(plain, torch.as_tensor(xv), torch.as_tensor(yv)) > best


def test_a_warm_start_with_held_out_episodes_reports_their_mse_per_round(tmp_path, sr_checkpoint):
    from sonobot.agents.train import PPOConfig, TrainConfig, train

    cfg = TrainConfig(pipeline="ours", sr_checkpoint=str(sr_checkpoint), steps=0, envs=1, run_dir=str(tmp_path / "run"),
                      env_options={"image_size": 64, "max_episode_seconds": 1.0}, ppo=PPOConfig(n_steps=32, batch_size=32),
                      bc=BCConfig(episodes=3, dagger_rounds=1, dagger_episodes=2, epochs=2, val_fraction=0.3))
    train(cfg, progress=False)
    rounds = json.loads((tmp_path / "run" / "bc.json").read_text())["rounds"]
    assert [r["driver"] for r in rounds] == ["expert", "policy"]
    for r in rounds:
        assert 0 < r["val_samples"] < r["samples"] and np.isfinite(r["val_mse"]) and 1 <= r["val_epoch"] <= 2
        assert r["val_r2"] is None or r["val_r2"] <= 1
    assert rounds[1]["val_samples"] > rounds[0]["val_samples"]  # the held-out episodes of every round so far
