"""The benchmark and the gallery run end to end (tiny budgets) through the CLI."""

import json

from sonobot.cli import main


def test_bench_ultrasound_writes_json(tmp_path):
    out = tmp_path / "us.json"
    assert main(["bench", "ultrasound", "--json", str(out), "--frames", "5", "--repeats", "1"]) == 0
    data = json.loads(out.read_text())
    assert data["image_ms"] > 0 and data["mi_ms"] > 0 and data["threads"] == 1
    assert set(data["by_phantom"]) == {"phantom1", "phantom2", "phantom3", "spine"}


def test_us_gallery_writes_png(tmp_path):
    out = tmp_path / "gallery.png"
    assert main(["experiment", "us-gallery", "--out", str(out), "--seed", "1"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
