"""``sonobot bench ultrasound`` runs end to end (tiny budget) through the CLI."""

import json

from sonobot.cli import main


def test_bench_ultrasound_writes_json(tmp_path):
    out = tmp_path / "us.json"
    assert main(["bench", "ultrasound", "--json", str(out), "--frames", "5", "--repeats", "1"]) == 0
    data = json.loads(out.read_text())
    assert data["image_ms"] > 0 and data["mi_ms"] > 0 and data["threads"] == 1
    assert set(data["by_phantom"]) == {"phantom1", "phantom2", "phantom3", "spine"}
