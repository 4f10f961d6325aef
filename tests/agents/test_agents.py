"""Training, checkpoints, resume, evaluation and the demo, end to end on tiny budgets."""

import json
import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from sonobot.agents.policy import TrainedPolicy
from sonobot.evaluation import evaluate

ENV = ["--image-size", "64", "--max-episode-seconds", "2"]


def sonobot(*args, cwd=None):
    proc = subprocess.run([sys.executable, "-m", "sonobot.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=600)
    return proc


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory, sr_checkpoint):
    """Train 64 steps, then resume to 128: the round trip of `sonobot train`."""
    run = tmp_path_factory.mktemp("run") / "ours"
    base = ["train", "--pipeline", "ours", "--sr", str(sr_checkpoint), "--run-dir", str(run), "--envs", "2",
            "--n-steps", "32", "--batch-size", "32", "--checkpoint-every", "64", "--bc-episodes", "1", "--dagger-rounds", "1", "--dagger-episodes", "2",
            "--env-variant", "motion=static", "--env-variant", "motion=moving,interference=occlusion", "--history", "1", *ENV]
    first = sonobot(*base, "--steps", "64")
    assert first.returncode == 0, first.stderr[-2000:]
    assert (run / "checkpoints" / "latest").read_text() == "step_64"
    again = sonobot(*base, "--steps", "64")
    assert again.returncode != 0 and "--resume" in again.stderr  # never overwrites a run
    resumed = sonobot(*base, "--steps", "128", "--resume")
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    return run


def test_train_checkpoint_resume_round_trip(trained_run):
    latest = trained_run / "checkpoints" / (trained_run / "checkpoints" / "latest").read_text()
    assert latest.name == "step_128"
    assert {"model.zip", "vecnormalize.pkl", "run.json", "sr.pt"} <= {p.name for p in latest.iterdir()}
    config = json.loads((trained_run / "config.json").read_text())
    assert config["pipeline"] == "ours"
    assert config["env_variants"] == [{"motion": "static"}, {"motion": "moving", "interference": "occlusion"}]
    assert config["history"] == 1
    policy = TrainedPolicy(latest)
    assert policy.model.observation_space.shape == (2 * 256 + 3,)  # [s_t, s_t-1, a_t-1]
    bc = json.loads((trained_run / "bc.json").read_text())
    assert bc["samples"] > 0  # warm start ran: demonstrations, then one DAgger round driven by the policy
    assert [r["driver"] for r in bc["rounds"]] == ["expert", "policy"] and bc["rounds"][1]["episodes"] == 2
    assert bc["critic_samples"] > 0 and bc["critic_mse"] >= 0  # the critic was fitted to the last rollouts
    assert bc["wall_s"] > 0  # the warm start's wall time, counted in a study's training time
    assert (trained_run / "curves.csv").read_text().startswith("timesteps,episode_reward")
    assert (trained_run / "progress.csv").exists()
    assert any(p.name.startswith("events.out.tfevents") for p in trained_run.rglob("*"))  # TensorBoard


def test_warm_start_of_the_raw_image_pipeline_fits_its_cnn(tmp_path):
    """p1's BC/DAgger fits take the envs' HWC images to the channel-first CNN (they once
    reached it unchanged and the fit failed on the channel count)."""
    run = tmp_path / "p1"
    proc = sonobot("train", "--pipeline", "p1", "--run-dir", str(run), "--envs", "1", "--steps", "0", "--bc-episodes", "1",
                   "--dagger-rounds", "1", "--dagger-episodes", "1", *ENV)
    assert proc.returncode == 0, proc.stderr[-2000:]
    bc = json.loads((run / "bc.json").read_text())
    assert [r["driver"] for r in bc["rounds"]] == ["expert", "policy"] and bc["critic_samples"] > 0
    assert all(np.isfinite(r["final_mse"]) for r in bc["rounds"])
    policy = TrainedPolicy(run / "checkpoints" / "step_0")  # and it loads and drives its env
    assert policy.model.observation_space.shape == (3, 64, 64)
    env = policy.make_env()
    try:
        summary, _ = evaluate(env, policy.act, episodes=1, seed=3, progress=False)
    finally:
        env.close()
    assert summary["episodes"] == 1


def test_evaluate_command_writes_the_figures(trained_run, tmp_path):
    latest = trained_run / "checkpoints" / "step_128"
    out = tmp_path / "eval.json"
    proc = sonobot("evaluate", "--policy", str(latest), "--episodes", "2", "--seed", "5", "--json", str(out))
    assert proc.returncode == 0, proc.stderr[-2000:]
    res = json.loads(out.read_text())
    for key in ("success_rate", "efficiency_mean", "efficiency_std", "time_to_image_s", "force_mean", "force_std", "safety_violations", "episodes"):
        assert key in res
    assert res["episodes"] == 2 and res["assists"] == []
    searched = tmp_path / "searched.json"
    proc = sonobot("evaluate", "--policy", str(latest), "--episodes", "1", "--seed", "5", "--set", "env.force_frame=surface",
                   "--set", 'assists=["sweep", "us_search", {name="ease_press", factor=0.3}, {name="us_centre", gain_n_per_mm=2}, "across_gain"]',
                   "--json", str(searched))
    assert proc.returncode == 0, proc.stderr[-2000:]
    recorded = json.loads(searched.read_text())
    assert [a["name"] for a in recorded["assists"]] == ["sweep", "us_search", "ease_press", "us_centre", "across_gain"]
    assert recorded["assists"][2] == {"name": "ease_press", "factor": 0.3}  # the assists' settings are recorded
    assert recorded["assists"][3] == {"name": "us_centre", "gain_n_per_mm": 2}
    assert recorded["env_options"] == {"force_frame": "surface"} and res["env_options"] == {}


def test_evaluation_is_deterministic_per_seed(trained_run):
    policy = TrainedPolicy(trained_run / "checkpoints" / "step_128")
    env = policy.make_env()
    a, ra = evaluate(env, policy.act, 2, seed=3, progress=False)
    b, rb = evaluate(env, policy.act, 2, seed=3, progress=False)
    env.close()
    assert a == b and [r.steps for r in ra] == [r.steps for r in rb]


def test_corrupt_or_mismatched_checkpoint_is_refused(trained_run, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(trained_run / "checkpoints" / "step_128", bad)
    (bad / "model.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="model.zip"):
        TrainedPolicy(bad)
    shutil.copy2(trained_run / "checkpoints" / "step_128" / "model.zip", bad / "model.zip")
    meta = json.loads((bad / "run.json").read_text())
    for text, message in ((json.dumps(dict(meta, format=99)), "format"), ("[1, 2]", "format"), ("{", "corrupt")):
        (bad / "run.json").write_text(text)
        with pytest.raises(ValueError, match=message):
            TrainedPolicy(bad)
    (bad / "run.json").unlink()
    with pytest.raises(ValueError, match="run.json is missing"):
        TrainedPolicy(bad)
    (bad / "run.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="expects observations|image size|image_size"):
        TrainedPolicy(bad).make_env(image_size=128)
    with pytest.raises(ValueError, match="not a folder"):
        TrainedPolicy(tmp_path / "nowhere")


def test_demo_runs_end_to_end_and_writes_its_files(tmp_path):
    proc = sonobot("demo", "--episodes", "1", "--seconds", "3", "--out", str(tmp_path / "demo"), "--controller", "scripted")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert 1000 < (tmp_path / "demo" / "episode_0.mp4").stat().st_size <= 5_000_000
    assert (tmp_path / "demo" / "force_0.png").exists()
    assert "success" in proc.stdout and str((tmp_path / "demo").resolve()) in proc.stdout
    summary = json.loads((tmp_path / "demo" / "summary.json").read_text())
    assert summary["label"] == "privileged controller" and summary["videos"] == ["episode_0.mp4"] and summary["episodes"] == 1


def test_demo_with_the_us_search_and_its_bad_input(tmp_path):
    proc = sonobot("demo", "--episodes", "1", "--seconds", "2", "--phantom", "spine", "--us-search", "--out", str(tmp_path / "demo"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    # named by how it was made: PPO fine-tuned from the imitation warm start, never a bare "PPO policy"
    assert ("shipped policy 'us_ppo' (PPO, 204800 steps, fine-tuned from its warm start: imitation of the privileged "
            "controller (behaviour cloning on 80 demonstrations + 20 DAgger rounds)) and the US search") in proc.stdout
    assert "PPO policy" not in proc.stdout and "spine" in proc.stdout
    assert (tmp_path / "demo" / "episode_0.mp4").exists()
    proc = sonobot("demo", "--controller", "scripted", "--us-search", "--out", str(tmp_path / "bad"))
    assert proc.returncode == 2 and "--controller scripted" in proc.stderr and not (tmp_path / "bad").exists()
    proc = sonobot("demo", "--us-search-settings", '{"max_growth": 1}', "--out", str(tmp_path / "bad"))
    assert proc.returncode == 2 and "give that too" in proc.stderr and not (tmp_path / "bad").exists()


def test_policy_names_resolve_to_the_shipped_policies_and_refuse_ambiguity(trained_run, tmp_path, monkeypatch):
    from sonobot.agents import policy as policy_module
    from sonobot.agents.policy import SHIPPED_POLICIES, load_shipped_policy, policy_or_shipped

    from sonobot.agents.asymmetric import actor_space, is_asymmetric

    default = policy_or_shipped(None)  # shipped: the us pipeline's warm start fine-tuned by PPO
    assert default.path == policy_or_shipped("us_ppo").path == SHIPPED_POLICIES["us_ppo"]
    assert policy_or_shipped("phantom1").path == SHIPPED_POLICIES["phantom1"]
    general = policy_or_shipped("general")  # shipped: one policy for all four phantoms
    assert general.path == SHIPPED_POLICIES["general"] and general.config.env_options["phantom"] == "any"
    assert general.config.history == 1 and general.make_env(phantom="spine").observation_space.shape == general.model.observation_space.shape
    assert default.config.pipeline == "us" and default.config.env_options == general.config.env_options
    assert is_asymmetric(default.model) and actor_space(default.model) == default.make_env().observation_space  # the actor: the env's observation
    with pytest.raises(ValueError, match="no shipped policy is called 'tiny'"):
        load_shipped_policy("tiny")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "general").mkdir()  # a folder called like a shipped policy: the user must say which
    with pytest.raises(ValueError, match=r"pass \./general"):
        policy_or_shipped("general")
    proc = sonobot("demo", "--episodes", "1", "--seconds", "1", "--out", str(tmp_path / "demo"),
                   "--policy", str(trained_run / "checkpoints" / "step_128"), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "+ 128 PPO steps" in proc.stdout and (tmp_path / "demo" / "episode_0.mp4").exists()  # warm start, then PPO
    proc = sonobot("demo", "--policy", "general", "--out", str(tmp_path / "demo"), cwd=tmp_path)
    assert proc.returncode == 2 and "./general" in proc.stderr  # nothing ran
    monkeypatch.setitem(policy_module.SHIPPED_POLICIES, "general", tmp_path / "not_installed")
    monkeypatch.chdir(trained_run)
    with pytest.raises(ValueError, match="does not ship the policy 'general'"):
        policy_or_shipped("general")


def test_bad_cli_input_gives_a_clear_error():
    proc = sonobot("train", "--pipeline", "ours", "--run-dir", "/tmp/x", "--steps", "10")
    assert proc.returncode == 2 and "needs --sr" in proc.stderr


def test_env_variants_give_each_env_its_options_and_refuse_bad_ones(tmp_path):
    from sonobot.agents.train import TrainConfig, _vec_env, parse_env_variant

    assert parse_env_variant("motion=moving, interference=occlusion") == {"motion": "moving", "interference": "occlusion"}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_env_variant("motion")
    with pytest.raises(ValueError, match=r"env_variants\[1\].*motion must be one of"):
        TrainConfig(pipeline="p1", env_variants=({}, {"motion": "wobbly"}))
    with pytest.raises(ValueError, match=r"env_variants\[0\]: unknown or not overridable option\(s\) \['colour'\]"):
        TrainConfig(pipeline="p1", env_variants=({"colour": "red"},))
    cfg = TrainConfig(pipeline="p1", envs=3, env_options={"image_size": 32, "max_episode_seconds": 1},
                      env_variants=({"motion": "static"}, {"motion": "moving", "interference": "occlusion"}))
    assert [cfg.env_kwargs(k)["motion"] for k in range(3)] == ["static", "moving", "static"]
    venv = _vec_env(cfg, None, 1, seed=0)
    try:
        assert venv.envs[0].unwrapped.cfg.motion == "static" and venv.envs[0].unwrapped.cfg.image_size == 32
    finally:
        venv.close()
    from sonobot.agents.train import train

    with pytest.raises(ValueError, match=r"variants 2-2 \(from 1\) would never run; give --envs 2"):  # before any folder is made
        train(replace(cfg, envs=1, run_dir=str(tmp_path / "run")), progress=False)
    assert not (tmp_path / "run").exists()


def test_bc_config_refuses_an_unknown_expert_boost():
    from sonobot.agents.bc import BCConfig

    assert BCConfig(expert_boost="proportional").expert_boost == "proportional"
    with pytest.raises(ValueError, match="expert_boost must be one of"):
        BCConfig(expert_boost="derivative")


def test_bc_config_builds_the_labelling_controller_and_refuses_forces_past_its_limit():
    from sonobot.agents.bc import BCConfig

    expert = BCConfig(expert_press_force=15.0, expert_max_boost=0.0, expert_recover_force=4.0).expert_config()
    assert (expert.press_force, expert.max_press_boost, expert.recover_force) == (15.0, 0.0, 4.0)
    assert (BCConfig().expert_config().press_force, BCConfig().expert_config().recover_force) == (12.0, None)
    with pytest.raises(ValueError, match="press_force \\+ max_press_boost must stay within max_force"):
        BCConfig(expert_press_force=15.0, expert_max_boost=3.0)
    with pytest.raises(ValueError, match="recover_force"):
        BCConfig(expert_recover_force=-1.0)
    with pytest.raises(ValueError, match="yaw_blind"):
        BCConfig(expert_yaw_blind="sometimes")
    with pytest.raises(ValueError, match="sweep_amplitude"):
        BCConfig(expert_sweep=0.5)


def test_resume_sees_the_same_sr_file_named_two_ways_as_the_same_run(tmp_path, monkeypatch):
    from sonobot.agents.train import TrainConfig, _resume_view

    monkeypatch.chdir(tmp_path)
    rel = TrainConfig(pipeline="ours", sr_checkpoint="sr.pt", steps=10)
    assert _resume_view(rel) == _resume_view(replace(rel, sr_checkpoint=str(tmp_path / "sr.pt"), steps=1000))
    assert _resume_view(rel) != _resume_view(replace(rel, seed=1))


def test_history_appends_the_last_observations_and_actions(sr_checkpoint):
    from sonobot.agents.pipelines import make_env
    from sonobot.agents.train import TrainConfig

    plain = make_env("p3", {"image_size": 64, "max_episode_seconds": 2}, str(sr_checkpoint))
    env = make_env("p3", {"image_size": 64, "max_episode_seconds": 2}, str(sr_checkpoint), history=2)
    try:
        d = plain.observation_space.shape[0]
        assert env.observation_space.shape == (3 * d + 2 * 3,)
        o0, _ = env.reset(seed=3)
        p0, _ = plain.reset(seed=3)
        assert np.allclose(o0[:d], p0) and np.allclose(o0[d:2 * d], p0) and np.allclose(o0[2 * d:3 * d], p0) and not o0[3 * d:].any()
        a1, a2 = np.array([0.1, -0.2, -0.5], np.float32), np.array([0.0, 0.3, -0.8], np.float32)
        o1 = env.step(a1)[0]
        p1 = plain.step(a1)[0]
        o2 = env.step(a2)[0]
        p2 = plain.step(a2)[0]
        assert np.allclose(o1[:d], p1) and np.allclose(o2[:d], p2)  # same seed, same actions: same trajectory
        assert np.allclose(o2[d:2 * d], p1) and np.allclose(o2[2 * d:3 * d], p0)
        assert np.allclose(o2[3 * d:], np.concatenate([a2, a1]))  # newest action first
        again, _ = env.reset(seed=4)
        assert not again[3 * d:].any() and np.allclose(again[d:2 * d], again[:d])  # a reset forgets the past
    finally:
        env.close()
        plain.close()
    with pytest.raises(ValueError, match="history must be an integer in"):
        TrainConfig(pipeline="p3", sr_checkpoint="sr.pt", history=-1)
    with pytest.raises(ValueError, match="pipeline 'p1'"):
        TrainConfig(pipeline="p1", history=1)


def test_a_warm_start_stopped_between_rounds_resumes_to_the_same_policy(tmp_path, monkeypatch, sr_checkpoint):
    """A stop inside the BC/DAgger warm start loses at most the round in progress: `--resume`
    continues from the last saved round, and the warm-started policy equals that of a run
    that never stopped."""
    import torch

    from sonobot.agents import bc
    from sonobot.agents.bc import BCConfig
    from sonobot.agents.train import PPOConfig, TrainConfig, can_resume, train

    def config(name):
        return TrainConfig(pipeline="ours", sr_checkpoint=str(sr_checkpoint), steps=0, envs=1, run_dir=str(tmp_path / name),
                           env_options={"image_size": 64, "max_episode_seconds": 1.0}, ppo=PPOConfig(n_steps=32, batch_size=32),
                           bc=BCConfig(episodes=1, dagger_rounds=2, dagger_episodes=1, epochs=2))

    whole = train(config("whole"), progress=False)
    real = bc.rollout_labelled

    def stop_in_round_2(*args, **kwargs):
        if kwargs.get("desc") == "DAgger round 2":
            raise KeyboardInterrupt  # the session is stopped inside the last round
        return real(*args, **kwargs)

    monkeypatch.setattr(bc, "rollout_labelled", stop_in_round_2)
    stopped = config("stopped")
    with pytest.raises(KeyboardInterrupt):
        train(stopped, progress=False)
    run = tmp_path / "stopped"
    assert not (run / "checkpoints").exists() and can_resume(run)
    assert json.loads((run / "warm_start" / "progress.json").read_text())["rounds_done"] == 2
    with pytest.raises(ValueError, match="--resume"):
        train(stopped, progress=False)  # never starts the stopped run over
    monkeypatch.setattr(bc, "rollout_labelled", real)
    broken = tmp_path / "broken"  # the same stopped run with a round's data lost
    shutil.copytree(run, broken)
    (broken / "config.json").write_text(json.dumps(dict(json.loads((run / "config.json").read_text()), run_dir=str(broken))))
    (broken / "warm_start" / "round_0.npz").unlink()
    with pytest.raises(ValueError, match="incomplete or corrupt"):
        train(config("broken"), resume=True, progress=False)
    resumed = train(stopped, resume=True, progress=False)
    assert not (run / "warm_start").exists()  # its rounds now live in step_0
    a, b = (TrainedPolicy(p).model.policy.state_dict() for p in (whole, resumed))
    assert all(torch.equal(a[k], b[k]) for k in a)
    rounds = json.loads((run / "bc.json").read_text())["rounds"]
    assert [r["round"] for r in rounds] == [0, 1, 2] and rounds[0]["wall_s"] <= rounds[2]["wall_s"]
    assert [r["final_mse"] for r in rounds] == [r["final_mse"] for r in json.loads((tmp_path / "whole" / "bc.json").read_text())["rounds"]]
    with pytest.raises(ValueError, match="no warm start in progress"):
        train(config("never_started"), resume=True, progress=False)


def test_init_from_starts_a_run_from_a_trained_policy_and_refuses_one_that_does_not_fit(trained_run, tmp_path, sr_checkpoint):
    """--init-from: the run starts from the checkpoint's weights and normalization (a warm start
    with a vanishing learning rate leaves them as they were) and brings its SR model."""
    import torch

    from sonobot.agents.bc import BCConfig
    from sonobot.agents.train import PPOConfig, TrainConfig, train

    init = trained_run / "checkpoints" / "step_128"
    cfg = TrainConfig(pipeline="ours", steps=0, envs=1, run_dir=str(tmp_path / "tuned"), init_from=str(init), history=1,
                      env_options={"image_size": 64, "max_episode_seconds": 1.0}, ppo=PPOConfig(n_steps=32, batch_size=32),
                      bc=BCConfig(episodes=1, epochs=1, learning_rate=1e-12))
    tuned = TrainedPolicy(train(cfg, progress=False))
    before = TrainedPolicy(init)
    a, b = before.model.policy.state_dict(), tuned.model.policy.state_dict()
    assert all(torch.allclose(a[k], b[k], atol=1e-6) for k in a)
    assert tuned.obs_rms.count > before.obs_rms.count  # the normalization went on from the checkpoint's
    assert (tmp_path / "tuned" / "sr.pt").read_bytes() == (init / "sr.pt").read_bytes()
    # a fresh run's weights are not the checkpoint's: the comparison above could fail
    fresh = TrainedPolicy(train(replace(cfg, init_from=None, sr_checkpoint=str(sr_checkpoint), run_dir=str(tmp_path / "fresh")), progress=False))
    assert not all(torch.allclose(a[k], fresh.model.policy.state_dict()[k], atol=1e-6) for k in a)
    for changes, message in (({"history": 0}, "history is 1"), ({"ppo": PPOConfig(net_arch=(64, 64))}, "net_arch"),
                             ({"init_from": str(tmp_path / "nowhere")}, "not a folder"),
                             ({"sr_checkpoint": str(trained_run / "config.json")}, "leave --sr out")):
        with pytest.raises(ValueError, match=message):
            train(replace(cfg, run_dir=str(tmp_path / "refused"), **changes), progress=False)
    assert not (tmp_path / "refused").exists()  # refused before anything was written


def test_a_fine_tune_without_demonstrations_lets_the_policy_drive_from_the_first_round(trained_run, tmp_path, monkeypatch):
    """--init-from with --bc-episodes 0: no labeller-only round 0 (whose fit would undo part of
    the trained policy); the policy drives every round, and a stopped run resumes to the same
    policy. Without a policy to start from, DAgger rounds without demonstrations are refused."""
    import torch

    from sonobot.agents import bc
    from sonobot.agents.bc import BCConfig
    from sonobot.agents.train import PPOConfig, TrainConfig, train

    def config(name):
        return TrainConfig(pipeline="ours", steps=0, envs=1, run_dir=str(tmp_path / name), init_from=str(trained_run / "checkpoints" / "step_128"),
                           history=1, env_options={"image_size": 64, "max_episode_seconds": 1.0}, ppo=PPOConfig(n_steps=32, batch_size=32),
                           bc=BCConfig(episodes=0, dagger_rounds=2, dagger_episodes=1, epochs=2))

    whole = train(config("whole"), progress=False)
    rounds = json.loads((tmp_path / "whole" / "bc.json").read_text())["rounds"]
    assert [(r["round"], r["driver"]) for r in rounds] == [(1, "policy"), (2, "policy")]
    real = bc.rollout_labelled
    seen = []

    def stop_in_round_2(*args, **kwargs):
        seen.append(kwargs.get("desc"))
        if kwargs.get("desc") == "DAgger round 2":
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(bc, "rollout_labelled", stop_in_round_2)
    with pytest.raises(KeyboardInterrupt):
        train(config("stopped"), progress=False)
    assert seen == ["DAgger round 1", "DAgger round 2"]  # no demonstrations
    monkeypatch.setattr(bc, "rollout_labelled", real)
    resumed = train(config("stopped"), resume=True, progress=False)
    a, b = (TrainedPolicy(p).model.policy.state_dict() for p in (whole, resumed))
    assert all(torch.equal(a[k], b[k]) for k in a)
    with pytest.raises(ValueError, match="need --init-from"):
        replace(config("fresh"), init_from=None, sr_checkpoint=str(trained_run / "checkpoints" / "step_128" / "sr.pt"))


def test_a_policys_digest_follows_its_files_so_a_policy_replaced_at_one_path_is_not_taken_for_the_old(trained_run, tmp_path):
    from sonobot.agents.policy import EnsemblePolicy, policy_digest

    for step in ("step_64", "step_128"):
        shutil.copytree(trained_run / "checkpoints" / step, tmp_path / step)
    single = TrainedPolicy(tmp_path / "step_64")
    before = policy_digest(single)
    assert before == policy_digest(TrainedPolicy(trained_run / "checkpoints" / "step_64"))  # the same files
    assert before != policy_digest(TrainedPolicy(tmp_path / "step_128"))
    (tmp_path / "step_64" / "README.md").write_text("notes")  # a README is not the policy
    assert policy_digest(single) == before
    (tmp_path / "step_64" / "model.zip").write_bytes((tmp_path / "step_128" / "model.zip").read_bytes())
    assert policy_digest(single) != before  # retrained or replaced in place
    made = sonobot("ensemble", str(tmp_path / "step_64"), str(tmp_path / "step_128"), "--out", str(tmp_path / "ens"))
    assert made.returncode == 0, made.stderr[-2000:]
    ens = EnsemblePolicy(tmp_path / "ens")
    digest = policy_digest(ens)
    (tmp_path / "ens" / "member_1" / "vecnormalize.pkl").write_bytes(b"other")  # a member's file counts too
    assert policy_digest(ens) != digest


def test_an_ensemble_acts_with_its_members_mean_action_and_refuses_members_that_do_not_fit(trained_run, tmp_path):
    from sonobot.agents.policy import EnsemblePolicy, policy_or_shipped

    members = [trained_run / "checkpoints" / n for n in ("step_64", "step_128")]
    out = tmp_path / "ens"
    made = sonobot("ensemble", *map(str, members), "--out", str(out))
    assert made.returncode == 0, made.stderr[-2000:]
    assert sorted(p.name for p in out.iterdir()) == ["ensemble.json", "member_0", "member_1", "sr.pt"]  # one SR model
    ens = policy_or_shipped(str(out))
    assert isinstance(ens, EnsemblePolicy)
    singles = [TrainedPolicy(m) for m in members]
    env = ens.make_env()
    obs, info = env.reset(seed=7)
    acts = [p.act(obs, info) for p in singles]
    assert not np.allclose(acts[0], acts[1])  # two different policies: the mean is not either one
    np.testing.assert_allclose(ens.act(obs, info), (acts[0] + acts[1]) / 2, rtol=1e-6)
    env.close()
    evaluated = sonobot("evaluate", "--policy", str(out), "--episodes", "1", "--set", "env.image_size=64", "--set", "env.max_episode_seconds=2")
    assert evaluated.returncode == 0 and "success_rate" in evaluated.stdout, evaluated.stderr[-2000:]
    again = sonobot("ensemble", *map(str, members), "--out", str(out))
    assert again.returncode == 2 and "exists already" in again.stderr
    alone = sonobot("ensemble", str(members[0]), "--out", str(tmp_path / "alone"))
    assert alone.returncode == 2 and "at least two" in alone.stderr
    other = tmp_path / "other"
    shutil.copytree(members[0], other)
    meta = json.loads((other / "run.json").read_text())
    meta["config"]["history"] = 0
    (other / "run.json").write_text(json.dumps(meta))
    misfit = sonobot("ensemble", str(members[0]), str(other), "--out", str(tmp_path / "misfit"))
    assert misfit.returncode == 2 and "history" in misfit.stderr and not (tmp_path / "misfit").exists()
    grown = sonobot("ensemble", str(out), str(members[0]), "--out", str(tmp_path / "grown"))  # an ensemble adds its members
    assert grown.returncode == 0 and "of 3 policies" in grown.stdout, grown.stderr[-2000:]
    three = policy_or_shipped(str(tmp_path / "grown"))
    np.testing.assert_allclose(three.act(obs, info), (2 * acts[0] + acts[1]) / 3, rtol=1e-6)
    from sonobot.agents.train import TrainConfig, train

    with pytest.raises(ValueError, match="is an ensemble"):
        train(TrainConfig(pipeline="ours", init_from=str(out), history=1, run_dir=str(tmp_path / "tune")), progress=False)
    (out / "ensemble.json").write_text('{"format": 1, "members": ["member_0"]}')
    with pytest.raises(ValueError, match="at least two"):
        policy_or_shipped(str(out))


def test_an_export_drops_the_training_state_and_acts_as_the_checkpoint(trained_run, tmp_path):
    import zipfile

    checkpoint = trained_run / "checkpoints" / "step_128"  # 128 PPO steps: Adam holds two moments per weight
    out = tmp_path / "shipped"
    made = sonobot("export", str(checkpoint), "--out", str(out))
    assert made.returncode == 0, made.stderr[-2000:]
    assert sorted(p.name for p in out.iterdir()) == ["model.zip", "run.json", "sr.pt", "vecnormalize.pkl"]
    def optimizer_bytes(folder):
        with zipfile.ZipFile(folder / "model.zip") as z:
            return z.getinfo("policy.optimizer.pth").file_size
    assert optimizer_bytes(out) * 20 < optimizer_bytes(checkpoint)  # the moments are gone
    assert (out / "run.json").read_bytes() == (checkpoint / "run.json").read_bytes()  # PPO and imitation steps kept
    source, shipped = TrainedPolicy(checkpoint), TrainedPolicy(out)
    env = shipped.make_env()
    obs, info = env.reset(seed=3)
    for _ in range(3):
        np.testing.assert_array_equal(shipped.act(obs, info), source.act(obs, info))
        obs, *_, info = env.step(shipped.act(obs, info))
    env.close()
    again = sonobot("export", str(checkpoint), "--out", str(out))
    assert again.returncode == 2 and "exists already" in again.stderr
    no_readme = sonobot("export", str(checkpoint), "--out", str(tmp_path / "other"), "--readme", str(tmp_path / "missing.md"))
    assert no_readme.returncode == 2 and "--readme" in no_readme.stderr and not (tmp_path / "other").exists()
    made = sonobot("ensemble", str(checkpoint), str(out), "--out", str(tmp_path / "ens"))
    assert made.returncode == 0, made.stderr[-2000:]
    ensemble = sonobot("export", str(tmp_path / "ens"), "--out", str(tmp_path / "from_ens"))
    assert ensemble.returncode == 2 and "is an ensemble" in ensemble.stderr and not (tmp_path / "from_ens").exists()


def test_an_export_of_a_fine_tune_carries_its_warm_starts_record(trained_run, tmp_path):
    from sonobot.agents.export import export_policy
    from sonobot.agents.provenance import describe_folder
    from sonobot.experiments.generalisation import training_record

    warm, tuned = tmp_path / "warm", tmp_path / "tuned"  # a fine-tune of a folder that will not ship beside it
    shutil.copytree(trained_run / "checkpoints" / "step_64", warm)
    shutil.copytree(trained_run / "checkpoints" / "step_128", tuned)
    meta = json.loads((tuned / "run.json").read_text())
    meta["config"]["init_from"] = str(warm)
    (tuned / "run.json").write_text(json.dumps(meta))
    record = training_record(TrainedPolicy(tuned))
    assert record["ppo_steps"] == 128 + 64  # its own PPO steps and its warm start's
    out = export_policy(tuned, tmp_path / "shipped")
    assert json.loads((out / "run.json").read_text())["warm_start"] == json.loads((warm / "run.json").read_text())
    shutil.rmtree(warm)
    assert training_record(TrainedPolicy(out)) == record  # the record travels with the export
    assert describe_folder(out).startswith("imitation of the privileged controller") and "fine-tuned from its warm start: imitation" in describe_folder(out)
    with pytest.raises(ValueError, match="whose run.json is not here"):
        training_record(TrainedPolicy(tuned))


def test_a_policy_folder_holds_the_policy_only_and_the_sweep_is_an_assist(trained_run, tmp_path):
    from sonobot.agents.policy import EnsemblePolicy
    from sonobot.env.assists import apply_assists

    members = [str(trained_run / "checkpoints" / n) for n in ("step_64", "step_128")]
    made = sonobot("ensemble", *members, "--out", str(tmp_path / "plain"))
    assert made.returncode == 0, made.stderr[-2000:]
    old = sonobot("ensemble", *members, "--out", str(tmp_path / "swept"), "--sweep-force", "3")
    assert old.returncode == 2 and "--sweep-force" in old.stderr and not (tmp_path / "swept").exists()
    plain = EnsemblePolicy(tmp_path / "plain")
    env = apply_assists(plain.make_env(), [{"name": "sweep", "force_n": 3.0, "period_s": 8.0}])
    obs, info = env.reset(seed=7)
    np.testing.assert_array_equal(env.finish(plain.act(obs, info), info), plain.act(obs, info))  # after a reset: free air
    touching = dict(info, in_contact=True, time_s=2.0)  # a quarter turn: +3 N along x
    expected = np.clip(plain.act(obs, touching) + np.array([3.0, 0.0, 0.0]) / 15.0, -1, 1)
    np.testing.assert_allclose(env.finish(plain.act(obs, touching), touching), expected, rtol=1e-6)
    env.close()
    (tmp_path / "plain" / "sweep.json").write_text(json.dumps({"format": 1, "force_n": 3.0, "period_s": 8.0}))  # an earlier version's
    with pytest.raises(ValueError, match="holds sweep.json.*--sweep --sweep-settings '{\"force_n\": 3.0, \"period_s\": 8.0}'"):
        EnsemblePolicy(tmp_path / "plain")
    single = tmp_path / "single"
    shutil.copytree(members[0], single)
    meta = json.loads((single / "run.json").read_text())
    meta["config"]["action_mode"] = "position"
    meta["config"]["bc"].update(episodes=0, dagger_rounds=0)  # D2F runs have no warm start
    (single / "run.json").write_text(json.dumps(meta))
    d2f = TrainedPolicy(single).make_env()
    with pytest.raises(ValueError, match="action mode is 'position', not 'force'"):
        apply_assists(d2f, [{"name": "sweep"}])
    d2f.close()

def test_the_torch_device_is_checked_and_a_resume_may_change_it(tmp_path):
    import torch

    from sonobot.agents.train import TrainConfig, _resume_view, train

    cfg = TrainConfig(pipeline="p3", sr_checkpoint="sr.pt", steps=10, run_dir=str(tmp_path / "run"))
    assert cfg.device == "cpu" and TrainConfig(pipeline="p3", sr_checkpoint="sr.pt", device="cuda:1").device == "cuda:1"
    for bad in ("gpu", "cuda:x", "", 0):
        with pytest.raises(ValueError, match="device must be"):
            replace(cfg, device=bad)
    assert _resume_view(cfg) == _resume_view(replace(cfg, device="cuda"))  # where the updates run is not the run
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="no CUDA device"):
            train(replace(cfg, device="cuda"), progress=False)
        assert not (tmp_path / "run").exists()
