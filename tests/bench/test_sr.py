"""`sonobot bench sr`: the encoder timing command writes its figures."""

from __future__ import annotations

import json

from sonobot.cli import main


def test_bench_sr_writes_ms_per_frame(sr_checkpoint, tmp_path, capsys):
    out = tmp_path / "bench_sr.json"
    assert main(["bench", "sr", "--checkpoint", str(sr_checkpoint), "--repeats", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data["ms_per_frame"]) == {"1", "2", "64"} == set(data["reference_ms_per_frame"])
    assert all(v > 0 for v in data["ms_per_frame"].values()) and data["threads"] == 1
    assert "goal <= 1 ms" in capsys.readouterr().out
    assert main(["bench", "sr", "--checkpoint", str(tmp_path / "missing.pt"), "--repeats", "1"]) == 2
