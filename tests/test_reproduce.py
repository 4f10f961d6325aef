"""sonobot reproduce: every named config runs on its tiny budget and writes results/NAME/ with its manifest."""

from __future__ import annotations

import json
import tomllib
from dataclasses import fields

import pytest

from sonobot import config as cf
from sonobot import reproduce as rp
from sonobot.cli import main

NAMES = rp.names()
LEARNING = {n for n in NAMES if rp.read(rp.config_path(n))[0].experiment in ("pipelines", "f2d-vs-d2f", "ppo-runs", "engines")}
"""Configs that train by PPO: even their --quick trains and evaluates a policy (expensive)."""
SLOW = LEARNING | {"spine", "sr_offset"}
"""Also slow: the spine's episodes of the policy alone run to their time limit (it does not image the spine), and
sr_offset collects episodes first."""


def test_there_is_a_config_for_every_reported_experiment_and_each_is_valid(tmp_path):
    assert {"force_tracking", "us_gallery", "scripted", "paper", "table1", "best", "table2", "f2d_vs_d2f", "breathing", "spine",
            "sr_offset"} <= set(NAMES)
    for name in NAMES:
        meta, data = rp.read(rp.config_path(name))
        for quick in (False, True):
            _, settings, out = rp.settings(name, quick, [], tmp_path / "results", tmp_path / "runs")
            path = rp.write_config(meta.experiment, settings, tmp_path / f"{name}_{quick}.toml")  # every key checked
            assert out == tmp_path / "results" / name
            cls = rp.experiment_config_class(meta.experiment)  # the round trip: file -> dataclass -> file
            own = {f.name for f in fields(cls)}
            written = tomllib.loads(path.read_text())
            cfg = cf.from_dict(cls, {k: v for k, v in written.items() if k in own})
            assert cfg == cf.from_dict(cls, {k: v for k, v in settings.items() if k in own})
            assert cf.from_dict(cls, tomllib.loads(cf.to_toml(cfg))) == cfg
            assert {k: v for k, v in written.items() if k not in own} == {k: v for k, v in settings.items() if k not in own}
        assert set(meta.quick) <= set(data) | set(meta.quick)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.expensive) if n in SLOW else n for n in NAMES])
def test_reproduce_quick_writes_the_figure_its_table_and_its_manifest(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", name, "--quick"]) == 0
    out = tmp_path / "results" / name
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["quick"] is True and manifest["command"] == f"sonobot reproduce {name} --quick"
    assert {"commit", "config", "seeds", "machine", "produced_by", "wall_s"} <= set(manifest)
    assert next(manifest["config"][k] for k in ("out_dir", "out", "json") if k in manifest["config"]).startswith("results/")
    made = {p.name for p in out.iterdir()} - {"manifest.json", "config.toml", "table.md"}
    assert made and all((out / m).stat().st_size > 0 for m in made)  # the experiment's JSON, CSV and PNG
    table = (out / "table.md").read_text()
    assert manifest["produced_by"] in table and "Quick budget" in table
    meta, _ = rp.read(rp.config_path(name))
    if meta.experiment != "us-gallery":
        assert "|---|" in table
    for step in meta.before:  # best: the swept ensemble it builds first, in runs/
        assert (tmp_path / step.makes.replace("{runs}", f"runs/{name}-quick")).exists()


def test_the_written_config_runs_the_same_episodes_again(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "scripted", "--quick", "--set", "seed=7"]) == 0
    first = json.loads((tmp_path / "results" / "scripted" / "scripted.json").read_text())
    assert first["seed"] == 7 and json.loads((tmp_path / "results" / "scripted" / "manifest.json").read_text())["seeds"] == {"seed": 7}
    assert main(["experiment", "scripted", "--config", "results/scripted/config.toml", "--out-dir", "again"]) == 0
    again = json.loads((tmp_path / "again" / "scripted.json").read_text())
    for s in (first, again):
        s.pop("wall_s"), s.pop("machine")
    assert again == first


def test_bad_names_and_keys_are_refused_before_anything_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "nope"]) == 2
    assert "no config 'nope'" in capsys.readouterr().err
    assert main(["reproduce", "scripted", "--quick", "--set", "episods=3"]) == 2
    assert "episods" in capsys.readouterr().err
    assert main(["reproduce", "table1", "--quick", "--set", "force_frame=tool"]) == 2
    assert "force_frame" in capsys.readouterr().err
    assert not (tmp_path / "results" / "scripted" / "scripted.json").exists() and not (tmp_path / "results" / "table1").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('episodes = 1\n[reproduce]\nexperiment = "scripted"\ntitle = "x"\nproduced_by = "reinforcement learning"\n')
    assert main(["reproduce", str(bad)]) == 2
    assert "produced_by" in capsys.readouterr().err


def test_the_experiments_take_a_config_file_and_set(tmp_path, capsys):
    cfg = tmp_path / "ft.toml"
    cfg.write_text(cf.to_toml(cf.from_dict(__import__("sonobot.experiments.force_tracking", fromlist=["Config"]).Config,
                                           {"runs": 1, "seconds": 9.0, "out_dir": str(tmp_path), "json": str(tmp_path / "ft.json")})))
    assert main(["experiment", "force-tracking", "--config", str(cfg), "--set", "seed=3"]) == 0
    summary = json.loads((tmp_path / "ft.json").read_text())
    assert summary["seed"] == 3 and summary["seconds_per_run"] == 9.0 and summary["static"]["runs"] == 1
    assert main(["experiment", "force-tracking", "--config", str(cfg), "--runs", "2", "--set", "runs=3"]) == 2
    assert "runs is given twice" in capsys.readouterr().err


def test_docs_are_generated_from_the_results_folders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "scripted", "--quick"]) == 0
    assert main(["reproduce", "--docs", str(tmp_path / "results.md")]) == 0
    text = (tmp_path / "results.md").read_text()
    assert len(text.splitlines()) <= 300
    for name in NAMES:
        assert f"`sonobot reproduce {name}`" in text
    assert "privileged controller" in text and "imitation warm start" in text and "Tried and not adopted" in text
    assert "| phantom1/static | 100% |" in text  # the scripted table, from results/scripted/
    assert "## Not run yet" in text and "- `sonobot reproduce table2` (pipelines)" in text  # the configs without results here, one line each
    run = tmp_path / "results" / "runs" / "scratch_s1" / "checkpoints"  # a study's run stopped part-way, its state committed
    run.mkdir(parents=True)
    (run / "latest").write_text("step_20480")
    assert main(["reproduce", "--docs", str(tmp_path / "results.md")]) == 0
    assert "In progress (re-running resumes it): `scratch_s1` at step 20480" in (tmp_path / "results.md").read_text()


def test_a_result_names_the_default_policy_it_ran_with_not_todays(tmp_path):
    from sonobot.agents.policy import DEFAULT_POLICY

    (tmp_path / "config.toml").write_text("seed = 2000\n")  # no policy: the default shipped one
    assert rp._policy(tmp_path) == f"{DEFAULT_POLICY} (the default)"  # while it runs: today's
    (tmp_path / "manifest.json").write_text(json.dumps({"default_policy": "older"}))
    assert rp._policy(tmp_path) == "older (the default)"  # once written, what it ran with
    (tmp_path / "config.toml").write_text('policy = "general"\n')
    assert rp._policy(tmp_path) == "general"


def test_a_before_step_resumes_what_it_left_part_way(tmp_path, monkeypatch, capsys):
    import sonobot.cli

    monkeypatch.chdir(tmp_path)
    chain = tmp_path / "chain.toml"
    chain.write_text('episodes = 1\n[reproduce]\nexperiment = "scripted"\ntitle = "x"\nproduced_by = "privileged controller"\n'
                     '[[reproduce.before]]\ncommand = ["train", "--run-dir", "{runs}/warm"]\nmakes = "{runs}/warm/checkpoints/step_0"\n'
                     'resume_if = "{runs}/warm"\n')
    calls = []
    monkeypatch.setattr(sonobot.cli, "main", lambda argv: calls.append(list(argv)) or 1)  # the step "stops": nothing after it runs
    assert main(["reproduce", str(chain)]) == 2 and "reproduce.before" in capsys.readouterr().err
    (tmp_path / "runs" / "chain" / "warm").mkdir(parents=True)  # what a stopped warm start leaves
    assert main(["reproduce", str(chain)]) == 2
    assert calls == [["train", "--run-dir", "runs/chain/warm"], ["train", "--run-dir", "runs/chain/warm", "--resume"]]
    assert not (tmp_path / "results" / "chain").exists()  # a chain that stopped leaves no results folder (no config.toml either)
