"""sonobot experiment ppo-runs: runs trained or resumed per seed, the warm start on the same held-out episodes, the target."""

import json

from sonobot.cli import main
from sonobot.experiments.ppo_runs import spread, verdict

TINY = ["--seeds", "1", "--steps", "64", "--envs", "1", "--checkpoint-every", "32", "--eval-every", "32", "--eval-episodes", "1",
        "--final-episodes", "1", "--sets", "ppo.n_steps=32", "ppo.batch_size=32", "ppo.critic_warmup_steps=0", "env_options.max_episode_seconds=2.0",
        "env_variants=[]"]  # one env: the fine-tune's two variants would need two


def test_the_target_reads_the_warm_start_plus_one_standard_error():
    warm = {"success_rate": 0.875, "episodes": 100, "efficiency_mean": 0.9}
    assert verdict(warm, [{"success_rate": 0.91, "efficiency_mean": 0.9}])["met"]  # 0.875 + 0.033 = 0.908
    assert not verdict(warm, [{"success_rate": 0.90, "efficiency_mean": 0.95}])["met"]
    assert not verdict(warm, [{"success_rate": 0.95, "efficiency_mean": 0.89}])["met"]  # efficiency lower
    assert verdict(warm, [{"success_rate": 0.88, "efficiency_mean": 0.9}, {"success_rate": 0.94, "efficiency_mean": 0.92}])["met"]
    assert spread([None, 1.0, 3.0]) == {"mean": 2.0, "min": 1.0, "max": 3.0} and spread([None])["mean"] is None


def test_a_tiny_finetune_trains_then_skips_and_writes_the_curve(tmp_path):
    out = tmp_path / "ppo_runs.json"
    args = ["experiment", "ppo-runs", *TINY, "--run-dirs", str(tmp_path / "runs"), "--json", str(out)]
    assert main(args) == 0
    data = json.loads(out.read_text())
    run = data["runs"][0]
    assert run["ppo_steps"] == 64 and [r["step"] for r in run["curve"]] == [0, 32, 64]
    assert run["curve"][0] == {"step": 0, **data["warm_start"]["curve"]}  # the warm start opens every curve
    assert data["warm_start"]["policy"] == "general" and {"met", "needed_success"} <= set(data["target"])
    assert out.with_suffix(".png").stat().st_size > 0
    checkpoint = (tmp_path / "runs" / "ft_s1" / "checkpoints" / "latest").read_text()
    assert main(args) == 0  # finished: skipped, its evaluations read back
    assert json.loads(out.read_text())["runs"] == data["runs"]
    assert (tmp_path / "runs" / "ft_s1" / "checkpoints" / "latest").read_text() == checkpoint


def test_a_tiny_run_from_scratch_has_no_warm_start_and_its_training_curve(tmp_path):
    out = tmp_path / "scratch.json"
    tiny = [a for a in TINY if a != "ppo.critic_warmup_steps=0"]
    assert main(["experiment", "ppo-runs", *tiny, "--train-config", "configs/train/ppo_scratch.toml", "--name", "scratch",
                 "--curve-bins", "2", "--run-dirs", str(tmp_path / "runs"), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    run = data["runs"][0]
    assert data["warm_start"] is None and data["target"] is None and data["pipeline"] == "ours"
    assert [r["step"] for r in run["curve"]] == [32, 64] and run["run_dir"].endswith("scratch_s1")
    assert run["training_curve"]["step"] == [16.0, 48.0] and len(run["training_curve"]["episode_reward"]) == 2
    assert (tmp_path / "runs" / "scratch_s1" / "sr.pt").is_file()  # the shipped SR model, copied into the run


def test_bad_settings_are_refused_before_any_training(tmp_path, capsys):
    for bad, says in ((["--train-config", "configs/none.toml"], "no such file"), (["--sets", "ppo.n_steps=zero"], "ppo.n_steps"),
                      (["--final-episodes", "0"], "final_episodes"),
                      (["--train-config", "configs/train/ppo_scratch.toml", "--sr", "none.pt"], "none.pt")):
        try:
            rc = main(["experiment", "ppo-runs", *bad, "--run-dirs", str(tmp_path / "runs"), "--json", str(tmp_path / "f.json")])
        except SystemExit as exc:
            rc = exc.code
        assert rc != 0 and says in capsys.readouterr().err
    assert not (tmp_path / "runs").exists() and not (tmp_path / "f.json").exists()
