"""The learning experiments (pipelines, F2D vs D2F) end to end on tiny budgets, and their resume."""

import csv
import json
import subprocess
import sys


def tiny(steps=64, seeds=2):
    return ["--steps", str(steps), "--seeds", str(seeds), "--episodes", "2", "--envs", "2", "--n-steps", "32", "--batch-size", "32",
            "--checkpoint-every", "32", "--image-size", "64", "--max-episode-seconds", "2"]


def sonobot(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "sonobot.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=900)


def test_pipelines_experiment_writes_its_files_and_resumes(tmp_path, sr_checkpoint):
    where = ["--sr", str(sr_checkpoint), "--root", str(tmp_path / "runs"), "--out-dir", str(tmp_path / "results")]
    args = ["experiment", "pipelines", *tiny(), "--pipelines", "ours", "p3", *where]
    first = sonobot(*args)
    assert first.returncode == 0, first.stderr[-3000:]
    out = tmp_path / "results"
    rows = list(csv.DictReader((out / "pipelines.csv").open()))
    assert sorted((r["pipeline"], r["seed"]) for r in rows) == [("ours", "0"), ("ours", "1"), ("p3", "0"), ("p3", "1")]
    summary = json.loads((out / "pipelines.json").read_text())
    assert set(summary) >= {"ours", "p3", "study"} and len(summary["ours"]["success_rate_per_seed"]) == 2
    assert 0.0 <= summary["p3"]["success_rate"] <= 1.0 and summary["ours"]["paper_success_rate"] == 0.93
    assert (out / "pipelines_curves.png").stat().st_size > 1000
    walls = {p: p.read_text() for p in (tmp_path / "runs").glob("*/wall_time.csv")}
    assert len(walls) == 4
    again = sonobot(*args)  # finished runs are skipped, evaluations come from the cache
    assert again.returncode == 0, again.stderr[-3000:]
    assert {p: p.read_text() for p in walls} == walls
    assert json.loads((out / "pipelines.json").read_text())["ours"] == summary["ours"]
    longer = sonobot("experiment", "pipelines", *tiny(steps=128), "--pipelines", "p3", *where)  # a larger budget resumes the runs
    assert longer.returncode == 0, longer.stderr[-3000:]
    assert (tmp_path / "runs" / "p3__s0" / "checkpoints" / "latest").read_text() == "step_128"


def test_f2d_vs_d2f_experiment_trains_both_action_modes(tmp_path, sr_checkpoint):
    args = ["experiment", "f2d-vs-d2f", *tiny(seeds=1), "--sr", str(sr_checkpoint),
            "--root", str(tmp_path / "runs"), "--out-dir", str(tmp_path / "results"), "--budget-episodes", "1"]
    proc = sonobot(*args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "results" / "f2d_vs_d2f.json").read_text())
    assert summary["f2d"]["action_mode"] == "force" and summary["d2f"]["action_mode"] == "position"
    assert summary["study"]["env_options"]["stiffness_range"] == [1.0, 6.0]
    assert isinstance(summary["f2d_higher_reward_at_every_budget"], bool)
    for arm in ("f2d", "d2f"):  # one seed: its curve is the mean and has no spread
        curve = summary[arm]
        assert curve["reward_curve_per_seed"] == [curve["reward_curve_mean"]]
        assert all(v in (None, 0.0) for v in curve["reward_curve_seed_std"]) and len(curve["reward_curve_seed_std"]) == 10
    assert (tmp_path / "results" / "f2d_vs_d2f.png").exists()
    # --budget-episodes: every run's checkpoint at each 32-step budget, one episode each, cached in the run dir
    assert summary["checkpoint_steps"] == [32, 64] and summary["checkpoint_episodes"] == 1
    assert isinstance(summary["f2d_higher_checkpoint_reward_at_every_budget"], bool)
    for arm in ("f2d", "d2f"):
        cached = [json.loads((tmp_path / "runs" / f"{arm}__s0" / f"reward_step_{b}_1000_1.json").read_text()) for b in (32, 64)]
        assert summary[arm]["checkpoint_reward_per_seed"] == [[round(c["episode_reward"][0], 3) for c in cached]]
        assert all(c["episode_reward"][0] < 0 for c in cached)  # a 2 s episode away from the target: distance penalties
    assert (tmp_path / "results" / "f2d_vs_d2f_checkpoints.png").stat().st_size > 1000
    run_cfg = json.loads((tmp_path / "runs" / "d2f__s0" / "config.json").read_text())
    assert run_cfg["action_mode"] == "position" and run_cfg["env_options"]["stiffness_range"] == [1.0, 6.0]


def test_bad_study_options_are_refused(tmp_path):
    proc = sonobot("experiment", "pipelines", "--steps", "0", "--root", str(tmp_path))
    assert proc.returncode != 0 and "steps" in proc.stderr
    proc = sonobot("experiment", "f2d-vs-d2f", "--budget-episodes", "-1", "--root", str(tmp_path))
    assert proc.returncode != 0 and "--budget-episodes" in proc.stderr
    assert not any(tmp_path.iterdir())  # refused before any run starts


def test_checkpoint_at_takes_the_first_checkpoint_of_the_budget(tmp_path):
    from sonobot.experiments.learning import checkpoint_at

    for steps in (5000, 10000, 10240, 30720):
        (tmp_path / "checkpoints" / f"step_{steps}").mkdir(parents=True)
    (tmp_path / "checkpoints" / "latest").write_text("step_30720")
    assert checkpoint_at(tmp_path, 10000, 5000).name == "step_10000"
    assert checkpoint_at(tmp_path, 30000, 5000).name == "step_30720"  # saved on the first step past 30000
    assert checkpoint_at(tmp_path, 15000, 5000) is None and checkpoint_at(tmp_path, 35000, 5000) is None


def test_study_options_set_the_labelling_controller_of_every_warm_started_arm(tmp_path):
    import argparse

    from sonobot.experiments.learning import Arm, add_study_arguments, study_from_args, train_config

    parser = argparse.ArgumentParser()
    add_study_arguments(parser, root=str(tmp_path))
    args = parser.parse_args(["--sr", "sr.pt", "--bc-episodes", "4", "--expert-press-force", "15", "--expert-max-boost", "0",
                              "--expert-recover-force", "4", "--expert-yaw-blind", "unseen", "--expert-sweep-mm", "5"])
    study = study_from_args(args)
    cfg = train_config(study, Arm(name="ours", pipeline="ours"), seed=0)
    assert (cfg.bc.episodes, cfg.bc.expert_press_force, cfg.bc.expert_max_boost, cfg.bc.expert_recover_force) == (4, 15.0, 0.0, 4.0)
    expert = cfg.bc.expert_config()
    assert (expert.yaw_blind, expert.sweep_amplitude) == ("unseen", 0.005)
    assert train_config(study, Arm(name="d2f", pipeline="ours", action_mode="position"), seed=0).bc.episodes == 0
