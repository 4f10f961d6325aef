"""The gallery runs end to end (tiny budget) through the CLI."""

from sonobot.cli import main


def test_us_gallery_writes_png(tmp_path):
    out = tmp_path / "gallery.png"
    assert main(["experiment", "us-gallery", "--out", str(out), "--seed", "1"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
