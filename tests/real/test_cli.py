"""`sonobot real`: the --confirm refusal comes first, --dry-run, a stand-in run, check, replay; the extra is optional."""

import json
import sys

import numpy as np
import pytest

from sonobot.cli import main


@pytest.fixture
def nothing_opens(monkeypatch):
    """Fail the test if a robot, camera or US source is opened."""
    import sonobot.real.capture as capture
    import sonobot.real.ur as ur

    def boom(*a, **k):
        raise AssertionError("opened something")

    monkeypatch.setattr(capture, "open_source", boom)
    monkeypatch.setattr(ur.URRobot, "__init__", boom)


def test_a_real_arm_is_refused_without_confirm_before_anything_opens(nothing_opens, capsys):
    code = main(["real", "run", "--robot-ip", "192.168.1.10", "--camera", "0", "--us-source", "1", "--policy", "not-a-policy"])
    assert code == 2
    err = capsys.readouterr().err
    assert "--confirm" in err and "refusing to move a real arm" in err


def test_dry_run_checks_the_sources_and_never_connects(tmp_path, monkeypatch, capsys):
    import cv2

    import sonobot.real.ur as ur

    monkeypatch.setattr(ur.URRobot, "__init__", lambda *a, **k: (_ for _ in ()).throw(AssertionError("connected")))
    cam, us = tmp_path / "cam", tmp_path / "us"
    for d in (cam, us):
        d.mkdir()
        cv2.imwrite(str(d / "0.png"), np.full((240, 320, 3), 90, np.uint8))
    code = main(["real", "run", "--robot-ip", "192.168.1.10", "--camera", str(cam), "--us-source", str(us), "--dry-run"])
    out = capsys.readouterr().out
    assert code == 0
    assert "camera: folder" in out and "(128, 128, 3) uint8" in out and "us: folder" in out and "(128, 128) uint8" in out
    assert "would connect to the UR at 192.168.1.10" in out and "nothing was moved" in out
    assert main(["real", "run", "--robot-ip", "x", "--camera", str(tmp_path / "none"), "--dry-run"]) == 2
    assert "neither" in capsys.readouterr().err


def test_stand_in_run_then_replay(tmp_path, capsys):
    code = main(["real", "run", "--stand-in", "--us-source", "sim", "--seconds", "1", "--out", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    assert (tmp_path / "episode.h5").exists()
    assert main(["real", "replay", str(tmp_path / "episode.h5"), "--out", str(tmp_path / "ep.gif")]) == 0
    assert (tmp_path / "ep.gif").stat().st_size > 0
    assert main(["real", "run", "--stand-in", "--seconds", "0.2", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "episode_2.h5").exists()  # the first recording was not replaced


def test_check_writes_the_figures(tmp_path, capsys):
    out = tmp_path / "check.json"
    code = main(["real", "check", "--stand-in", "--no-realtime", "--seconds", "1", "--json", str(out), "--out", str(tmp_path / "rec")])
    figures = json.loads(out.read_text())
    assert code == 0, figures["targets_met"]
    assert {"force_mean", "force_std", "loop_hz", "late_cycle_fraction", "stop_latency_cycles"} <= set(figures)
    assert abs(figures["force_mean"] - 12.0) < 0.5 and figures["stop_latency_cycles"] <= 1
    assert "ConnectionLost" in figures["fault_errors"]["connection_drop"] and "SafetyStop" in figures["fault_errors"]["force_over_limit"]
    assert all((tmp_path / "rec" / f"{n}.h5").exists() for n in ("press", "connection_drop", "force_over_limit"))


def test_without_the_extra_the_error_names_it(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "h5py", None)
    assert main(["real", "replay", str(tmp_path / "x.h5")]) == 2
    assert "pip install sonobot[real]" in capsys.readouterr().err


def test_stand_in_speaks_ur_rtde():
    """Every method the stand-in offers exists under the same name in ur_rtde's interfaces."""
    rtde_control = pytest.importorskip("rtde_control")
    rtde_receive = pytest.importorskip("rtde_receive")
    from sonobot.real.standin import _Control, _Receive

    for fake, real in ((_Control, rtde_control.RTDEControlInterface), (_Receive, rtde_receive.RTDEReceiveInterface)):
        names = {n for c in fake.__mro__ for n in vars(c) if n[0].islower() and not n.startswith("_") and callable(getattr(fake, n))}
        assert names and not names - set(dir(real)), names - set(dir(real))
