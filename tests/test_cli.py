"""The command line: bad output paths refused before any work, expected errors as one line."""

from __future__ import annotations

import pytest

from sonobot.cli import main


@pytest.mark.parametrize("argv, match", [
    (["bench", "safety", "--episodes", "1", "--json", "{tmp}/afile/x.json"], "--json .* is a file, not a folder"),
    (["bench", "safety", "--episodes", "1", "--json", "{tmp}"], "--json .* is a folder, not a file"),
    (["bench", "safety", "--episodes", "1", "--json", "/proc/sonobot/x.json"], "--json /proc/sonobot/x.json: cannot write"),
    (["train", "--pipeline", "p1", "--steps", "8", "--run-dir", "{tmp}/afile"], "--run-dir .* is a file, not a folder"),
    (["experiment", "us-gallery", "--out", "{tmp}/afile/g.png"], "--out .* is a file, not a folder"),
])
def test_an_unwritable_output_is_refused_before_any_work(tmp_path, capsys, argv, match):
    (tmp_path / "afile").write_text("keep")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    import re

    assert re.search(match, err), err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before and (tmp_path / "afile").read_text() == "keep"


def test_an_os_error_is_one_line_and_a_non_zero_exit(monkeypatch, capsys):
    import sonobot.bench.safety as safety

    def denied(args):
        raise PermissionError(13, "Permission denied", "/data/run.json")

    monkeypatch.setattr(safety, "run", denied)
    assert main(["bench", "safety", "--episodes", "1"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("sonobot bench: error:") and "Permission denied" in err and "/data/run.json" in err
    assert err.count("\n") == 1
