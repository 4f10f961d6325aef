"""A run's folder: atomic checkpoints, the fallback from a corrupt latest one, logs trimmed
to the checkpoint a resume starts from."""

from __future__ import annotations

import json
import zipfile

import pytest

from sonobot.agents import rundir


def fake_checkpoint(folder, steps: int):
    folder.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(folder / "model.zip", "w") as z:
        z.writestr("data", "x" * 100)
    (folder / "vecnormalize.pkl").write_bytes(b"norm")
    (folder / "run.json").write_text(json.dumps({"format": 1, "timesteps": steps}))


def test_a_checkpoint_appears_whole_and_the_marker_follows(tmp_path):
    path = rundir.write_checkpoint(tmp_path, 64, lambda f: fake_checkpoint(f, 64))
    assert path.name == "step_64" and (tmp_path / "checkpoints" / "latest").read_text() == "step_64"
    assert not list((tmp_path / "checkpoints").glob("*.partial"))
    again = rundir.write_checkpoint(tmp_path, 64, lambda f: fake_checkpoint(f, 64))  # the same step again: replaced
    assert again == path and rundir.checkpoint_problem(path, needs_sr=False) is None

    def dies(folder):
        fake_checkpoint(folder, 96)
        raise KeyboardInterrupt  # stopped inside the write

    with pytest.raises(KeyboardInterrupt):
        rundir.write_checkpoint(tmp_path, 96, dies)
    assert rundir.latest_checkpoint(tmp_path) == path  # the half-written one is not seen
    rundir.remove_partial(tmp_path)
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["latest", "step_64"]


@pytest.mark.parametrize("damage", ["empty marker", "stale marker", "truncated zip", "no normalization", "bad run.json"])
def test_a_corrupt_latest_checkpoint_falls_back_with_a_warning(tmp_path, damage):
    for steps in (32, 64):
        rundir.write_checkpoint(tmp_path, steps, lambda f, s=steps: fake_checkpoint(f, s))
    ckpts = tmp_path / "checkpoints"
    if damage == "empty marker":
        (ckpts / "latest").write_text("")
    elif damage == "stale marker":
        (ckpts / "latest").write_text("step_999")
    elif damage == "truncated zip":
        z = ckpts / "step_64" / "model.zip"
        z.write_bytes(z.read_bytes()[:40])
    elif damage == "no normalization":
        (ckpts / "step_64" / "vecnormalize.pkl").unlink()
    else:
        (ckpts / "step_64" / "run.json").write_text("{")
    expected = ckpts / ("step_64" if "marker" in damage else "step_32")
    with pytest.warns(UserWarning, match=f"resuming from {expected.name}"):
        assert rundir.latest_checkpoint(tmp_path) == expected


def test_no_whole_checkpoint_is_none_and_says_why(tmp_path):
    assert rundir.latest_checkpoint(tmp_path) is None
    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints" / "latest").write_text("")
    with pytest.warns(UserWarning, match="no other checkpoint"):
        assert rundir.latest_checkpoint(tmp_path) is None


def test_trim_log_keeps_each_row_up_to_the_checkpoint_once(tmp_path):
    log = tmp_path / "curves.csv"
    log.write_text("timesteps,r\n10,1\n20,2\n20,2\n30,3\n40,4\n50,")  # a duplicate, and a row cut by a kill
    assert rundir.trim_log(log, "timesteps", 30) == 3
    assert log.read_text() == "timesteps,r\n10,1\n20,2\n30,3\n"
    wall = tmp_path / "wall_time.csv"
    wall.write_text("64,1.5\n128,2.0\n")
    assert rundir.trim_log(wall, 0, 64) == 1 and wall.read_text() == "64,1.5\n"
    assert rundir.trim_log(tmp_path / "missing.csv", 0, 10) == 0


def test_the_appending_progress_writer_keeps_earlier_rows_and_adds_columns(tmp_path):
    path = tmp_path / "progress.csv"
    path.write_text("a,time/total_timesteps\n1,32\n")
    writer = rundir.appending_csv_format(path)
    writer.write({"a": 2, "time/total_timesteps": 64}, {"a": None, "time/total_timesteps": None})
    writer.write({"a": 3, "time/total_timesteps": 96, "b": 7}, {"a": None, "time/total_timesteps": None, "b": None})
    writer.close()
    assert path.read_text() == "a,time/total_timesteps,b\n1,32,\n2,64,\n3,96,7\n"


@pytest.mark.parametrize("field, value", [("learning_rate", float("nan")), ("n_steps", 0), ("gamma", 1.5), ("target_kl", -1.0),
                                          ("net_arch", (256, 0)), ("batch_size", 2.5), ("clip_range", float("inf"))])
def test_ppo_config_fields_are_range_checked(field, value):
    from sonobot.agents.config import PPOConfig

    with pytest.raises(ValueError, match=f"PPOConfig.{field}"):
        PPOConfig(**{field: value})


def test_run_steps_reads_ppo_and_imitation_steps_and_an_older_run_json(tmp_path):
    from sonobot.agents.rundir import INIT_STEPS, lineage_steps, run_steps, write_init_steps

    assert run_steps({"timesteps": 0, "config": {}}) == (0, None)  # an older run.json: its timesteps, imitation unknown
    assert run_steps({"timesteps": 5, "ppo_steps": 9, "imitation_steps": 7}) == (9, 7)
    with pytest.raises(ValueError, match="PPO steps"):
        run_steps({"config": {}})
    run = tmp_path / "run"
    run.mkdir()
    assert lineage_steps(run, 10) == {"ppo_steps": 10, "imitation_steps": 0}
    (run / "bc.json").write_text(json.dumps({"samples": 300}))
    assert lineage_steps(run, 10) == {"ppo_steps": 10, "imitation_steps": 300}
    start = tmp_path / "start"
    start.mkdir()
    (start / "run.json").write_text(json.dumps({"timesteps": 40, "ppo_steps": 40, "imitation_steps": 1000}))
    write_init_steps(run, start)
    assert (run / INIT_STEPS).exists() and lineage_steps(run, 10) == {"ppo_steps": 50, "imitation_steps": 1300}
    (start / "run.json").write_text(json.dumps({"timesteps": 0}))  # a start made before the counts were recorded
    write_init_steps(run, start)
    assert lineage_steps(run, 10) == {"ppo_steps": 10, "imitation_steps": None}
