"""The experiments that run a trained policy (the shipped one): breathing/lifting, spine."""

import csv
import json
import shutil
import subprocess
import sys

import numpy as np

from sonobot.agents.policy import PRETRAINED_DIR
from sonobot.sim.motion import MOTION_VERSION


def sonobot(*args):
    return subprocess.run([sys.executable, "-m", "sonobot.cli", *args], capture_output=True, text=True, timeout=600)


def d2f_copy(tmp_path):
    """The shipped checkpoint copied to tmp_path/d2f and made a D2F one (its action a displacement)."""
    d2f = tmp_path / "d2f"
    shutil.copytree(PRETRAINED_DIR, d2f, ignore=shutil.ignore_patterns("general*", "*.md"))
    meta = json.loads((d2f / "run.json").read_text())
    meta["config"]["action_mode"] = "position"
    meta["config"]["bc"].update(episodes=0, dagger_rounds=0)
    (d2f / "run.json").write_text(json.dumps(meta))
    return d2f


def test_breathing_experiment_writes_traces_and_statistics(tmp_path):
    proc = sonobot("experiment", "breathing", "--episodes", "1", "--seconds", "3", "--out-dir", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "breathing.json").read_text())
    assert set(summary) >= {"breathing", "lifting"} and summary["breathing"]["episodes"] == 1
    rows = list(csv.DictReader((tmp_path / "breathing_traces.csv").open()))
    assert len(rows) == 2 * 30 and {r["case"] for r in rows} == {"breathing", "lifting"}
    breathing_surface = [float(r["surface_z"]) for r in rows if r["case"] == "breathing"]
    assert max(breathing_surface) - min(breathing_surface) > 0.002  # the surface really moves
    assert (tmp_path / "breathing.png").stat().st_size > 1000


def test_spine_experiment_evaluates_the_policy_on_the_spine(tmp_path):
    proc = sonobot("experiment", "spine", "--episodes", "2", "--us-search", "--out-dir", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "spine.json").read_text())
    assert summary["not retrained"]["episodes"] == 2 and summary["not retrained"]["trained_on"] == "phantom1"
    assert summary["not retrained"]["target_mm"] == [0.0, 0.0]  # the middle vertebra, under the midline
    assert summary["not retrained"]["on_target_radius_mm"] == 25.0  # half the 50 mm between vertebrae
    searched = summary["not retrained + US search"]
    assert searched["episodes"] == 2 and searched["us_search"]["period_s"] == 3.0
    assert 0 <= searched["on_target_rate"] <= searched["success_rate"] <= 1
    rows = list(csv.DictReader((tmp_path / "spine_episodes.csv").open()))
    assert [r["policy"] for r in rows] == ["not retrained"] * 2 + ["not retrained + US search"] * 2
    assert sum(r["success"] == "True" for r in rows[2:]) == round(2 * searched["success_rate"])
    ended = summary["not retrained"]["failed_final_probe_mm"]
    assert ended is None or (len(ended) == 2 and summary["not retrained"]["miss_offset_mm"] >= 0)
    assert (tmp_path / "spine.png").exists()


def test_policy_experiments_refuse_bad_input(tmp_path):
    proc = sonobot("experiment", "breathing", "--episodes", "0", "--out-dir", str(tmp_path))
    assert proc.returncode == 2 and "--episodes" in proc.stderr
    proc = sonobot("experiment", "spine", "--policy", str(tmp_path / "nope"), "--out-dir", str(tmp_path))
    assert proc.returncode == 2 and "nope" in proc.stderr
    d2f = d2f_copy(tmp_path)  # the search sets a force
    proc = sonobot("experiment", "spine", "--policy", str(d2f), "--us-search", "--episodes", "1", "--out-dir", str(tmp_path / "out"))
    assert proc.returncode == 2 and "--us-search" in proc.stderr and "'position'" in proc.stderr
    assert not (tmp_path / "out").exists()
    proc = sonobot("experiment", "spine", "--us-search", "--us-search-settings", '{"nope": 1}', "--out-dir", str(tmp_path / "out"))
    assert proc.returncode == 2 and "SearchConfig fields" in proc.stderr and not (tmp_path / "out").exists()
    proc = sonobot("experiment", "spine", "--policy", "general", "--out-dir", str(tmp_path / "out"))  # trained on "any": the spine too
    assert proc.returncode == 2 and "drew the spine" in proc.stderr and "--retrained" in proc.stderr and not (tmp_path / "out").exists()


def test_robustness_experiment_writes_table_one_and_resumes(tmp_path):
    args = ["experiment", "robustness", "--trials", "1", "--phantoms", "phantom1", "--conditions", "static", "interference-static",
            "--out-dir", str(tmp_path / "results"), "--cache-dir", str(tmp_path / "cache")]
    proc = sonobot(*args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = list(csv.DictReader((tmp_path / "results" / "robustness.csv").open()))
    assert {(r["condition"], r["method"]) for r in rows} == {(c, m) for c in ("static", "interference-static") for m in ("ours", "baseline")}
    cells = json.loads((tmp_path / "results" / "robustness.json").read_text())["cells"]
    assert set(cells["phantom1/static"]) == {"ours", "baseline"}
    cached = sorted(p.name for p in (tmp_path / "cache").iterdir())
    assert len(cached) == 4 and any("occlusion" in name for name in cached)
    assert not any("__motion" in name for name in cached)  # a static phantom does not depend on the motion model
    assert "| phantom1 |" in (tmp_path / "results" / "robustness.md").read_text()
    mtimes = {p: p.stat().st_mtime for p in (tmp_path / "cache").iterdir()}
    first = json.loads((tmp_path / "results" / "robustness.json").read_text())
    assert first["cells_from_cache"] == 0 and first["machine"]["packages"]["numpy"] == np.__version__
    assert all(json.loads(p.read_text())["machine"] == first["machine"] for p in mtimes)  # each cell says where it ran
    again = sonobot(*args)  # every cell comes from the cache
    assert again.returncode == 0 and {p: p.stat().st_mtime for p in mtimes} == mtimes
    assert json.loads((tmp_path / "results" / "robustness.json").read_text())["cells_from_cache"] == 4


def test_robustness_experiment_caches_a_square_phantom_apart_and_refuses_a_bad_yaw_range(tmp_path):
    args = ["experiment", "robustness", "--trials", "1", "--phantoms", "phantom3", "--conditions", "static", "--methods", "baseline",
            "--out-dir", str(tmp_path / "results"), "--cache-dir", str(tmp_path / "cache")]
    proc = sonobot(*args, "--yaw-range-deg", "0")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert [p.name.endswith("__yaw0.json") for p in (tmp_path / "cache").iterdir()] == [True]
    written = json.loads((tmp_path / "results" / "robustness.json").read_text())
    assert written["yaw_range_deg"] == 0.0 and written["cells"]["phantom3/static"]["baseline"]["small_yaw_episodes"] == 1
    bad = sonobot(*args[:-4], "--out-dir", str(tmp_path / "bad"), "--cache-dir", str(tmp_path / "bad_cache"), "--yaw-range-deg", "200")
    assert bad.returncode == 2 and "yaw_range_deg" in bad.stderr
    assert not (tmp_path / "bad_cache").exists()  # refused before any cell ran


def test_robustness_experiment_caches_ours_in_the_surface_frame_apart_and_refuses_it_for_the_baseline(tmp_path):
    cache = tmp_path / "cache"
    args = ["experiment", "robustness", "--trials", "1", "--phantoms", "phantom3", "--conditions", "static", "--cache-dir", str(cache)]
    for frame in ("world", "surface"):
        proc = sonobot(*args, "--methods", "ours", "--force-frame", frame, "--out-dir", str(tmp_path / frame))
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert json.loads((tmp_path / frame / "robustness.json").read_text())["force_frame"] == frame
    assert len(list(cache.iterdir())) == 2  # ours on another force control is another method
    bad = sonobot(*args, "--methods", "baseline", "--force-frame", "surface", "--out-dir", str(tmp_path / "bad"))
    assert bad.returncode == 2 and "--force-frame" in bad.stderr and not (tmp_path / "bad").exists()
    d2f = d2f_copy(tmp_path)  # its action is no force
    bad = sonobot(*args, "--methods", "ours", "--policy", str(d2f), "--force-frame", "surface", "--out-dir", str(tmp_path / "bad"))
    assert bad.returncode == 2 and "'position'" in bad.stderr and not (tmp_path / "bad").exists()
    assert len(list(cache.iterdir())) == 2


def test_robustness_experiment_finishes_ours_with_the_eased_press_the_search_and_the_centring_apart_in_its_cache(tmp_path):
    cache = tmp_path / "cache"
    args = ["experiment", "robustness", "--trials", "1", "--phantoms", "phantom3", "--conditions", "moved", "--methods", "ours",
            "--cache-dir", str(cache)]
    proc = sonobot(*args, "--out-dir", str(tmp_path / "plain"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    proc = sonobot(*args, "--out-dir", str(tmp_path / "eased"), "--ease-press", "--ease-settings", '{"factor": 0.4}', "--us-search")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len(list(cache.iterdir())) == 2  # another entry: ours finished otherwise is another method
    written = json.loads((tmp_path / "eased" / "robustness.json").read_text())
    assert written["ease_press"]["factor"] == 0.4 and written["us_search"]["period_s"] == 3.0
    assert "ease_press" not in json.loads((tmp_path / "plain" / "robustness.json").read_text())
    proc = sonobot(*args, "--out-dir", str(tmp_path / "centred"), "--us-centre", "--us-centre-settings", '{"min_match": 0.6}')
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len(list(cache.iterdir())) == 3
    assert all(p.name.endswith(f"__motion{MOTION_VERSION}.json") for p in cache.iterdir())  # keyed by the motion model
    assert json.loads((tmp_path / "centred" / "robustness.json").read_text())["us_centre"] == {"gain_n_per_mm": 3.0, "min_match": 0.6}
    for bad, message in ((["--ease-press", "--methods", "baseline"], "add ours to --methods"),
                         (["--us-centre", "--methods", "baseline"], "--us-centre finishes ours"),
                         (["--us-centre-settings", "{}"], "give that too"),
                         (["--ease-settings", '{"factor": 0.4}'], "give that too"), (["--ease-press", "--ease-settings", "[]"], "EaseConfig fields")):
        proc = sonobot(*args[:-4], *bad, "--out-dir", str(tmp_path / "bad"), "--cache-dir", str(tmp_path / "bad_cache"))
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr[-2000:]
    assert not (tmp_path / "bad_cache").exists() and not (tmp_path / "bad").exists()


def test_success_is_split_by_the_phantoms_yaw():
    from sonobot.evaluation import success_by_yaw

    rows = [{"success": True, "phantom_yaw_deg": 3.0}, {"success": False, "phantom_yaw_deg": -15.0},
            {"success": True, "phantom_yaw_deg": 12.0}, {"success": True, "phantom_yaw_deg": float("nan")}]
    assert success_by_yaw(rows) == {"small_yaw_episodes": 1, "small_yaw_success_rate": 1.0, "large_yaw_episodes": 2, "large_yaw_success_rate": 0.5}
    assert success_by_yaw([{"success": True}])["small_yaw_success_rate"] is None  # older cached episodes: no yaw
