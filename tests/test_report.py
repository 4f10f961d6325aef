"""``sonobot report``: the page's table of figures with labels and the paper's numbers, its episode
rows, plots and media, the media budget, and the page as a real browser shows it."""

import json
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from sonobot.evaluation import EpisodeResult, summarize
from sonobot.report import PAPER_TABLE_I, find_figures, write_report
from sonobot.viz.record import POLICY_ALONE, write_run
from sonobot.viz.video import EpisodeTrace, VideoConfig, VideoWriter


def _run_folder(root, episodes: int, videos: int, steps: int = 60, noisy: bool = False):
    """A run folder as `sonobot evaluate --out --video` writes it, from seeded made-up episodes
    (`noisy`: videos of noise, which H.264 cannot shrink)."""
    rng = np.random.default_rng(0)
    root.mkdir(parents=True, exist_ok=True)
    results, traces = [], []
    for k in range(episodes):
        ok = bool(rng.random() < 0.8)
        results.append(EpisodeResult(seed=1000 + k, success=ok, time_to_image_s=5.0 + k % 3 if ok else float("nan"),
                                     efficiency=0.9 if ok else float("nan"), force_mean=12.0, force_std=0.5, safety_violation=None,
                                     phantom="phantom1", steps=steps))
        trace = EpisodeTrace(seed=1000 + k, phantom="phantom1")
        for s in range(steps):
            trace.add({"time_s": s / 10, "normal_force": min(12.0, 0.3 * s), "last_action": np.array([0, 0, -12.0]),
                       "contact_ok": s > 40, "is_success": ok and s > 50, "safety_violation": None, "in_contact": s > 30}, "force")
        if k < videos:
            writer = VideoWriter(root / f"episode_{k}", VideoConfig())
            for s in range(4 if noisy else 20):
                frame = rng.integers(0, 255, (720, 1280, 3), dtype=np.uint8) if noisy else np.full((720, 1280, 3), (10 * s, 80, 160), np.uint8)
                writer.append(frame)
            trace.video = writer.close().name
        traces.append(trace)
    write_run(root, summarize(results), results, traces, label=POLICY_ALONE, made="imitation of the privileged controller, 0 PPO steps")
    return results


def _experiment(root):
    """An experiment's folder: Table I cells of ours and the baseline, and a training run's curves."""
    cells = {"phantom1/static": {"ours": {"success_rate": 0.97, "episodes": 30}, "baseline": {"success_rate": 0.6, "episodes": 30}},
             "phantom3/interference-moved": {"ours": {"success_rate": 0.77, "episodes": 30}}}
    from sonobot.agents.policy import SHIPPED_POLICIES

    settings = {"policy": str(SHIPPED_POLICIES["us_ppo"]), "us_search": {"max_growth": 1.0}}  # as an experiment writes them
    (root / "robustness.json").write_text(json.dumps({"cells": cells, **settings}))
    run = root / "runs" / "ours"
    run.mkdir(parents=True)
    lines = ["timesteps,episode_reward,episode_length,success,force_mean_n"]
    lines += [f"{64 * k},{k * 1.5},{200 - k},{int(k > 10)},12.0" for k in range(30)]
    (run / "curves.csv").write_text("\n".join(lines) + "\n")


def test_the_page_holds_the_figures_their_labels_the_papers_numbers_and_every_episode(tmp_path):
    results = _run_folder(tmp_path, episodes=12, videos=2)
    _experiment(tmp_path)
    page = write_report(tmp_path)
    text = page.read_text()
    figures = {f.source: f for f in find_figures(tmp_path)}
    assert figures["summary.json"].label == POLICY_ALONE and figures["summary.json"].paper["success_rate"] == "93% (Table II)"
    assert figures["robustness.json › cells › phantom1/static › ours"].paper["success_rate"] == f"{PAPER_TABLE_I['ours', 'static'][0]:.0%} (Table I)"
    ours = figures["robustness.json › cells › phantom1/static › ours"]
    assert ours.label == "policy + assists (us_search)" and ours.made.endswith("(PPO, 204800 steps, fine-tuned from its warm start: imitation of the privileged controller "
                                                                        "(behaviour cloning on 80 demonstrations + 20 DAgger rounds))")
    assert figures["robustness.json › cells › phantom1/static › baseline"].label == "scene-reconstruction baseline"
    assert figures["robustness.json › cells › phantom1/static › baseline"].made == ""
    assert figures["robustness.json › cells › phantom1/static › baseline"].paper["success_rate"] == "80% (Table I)"
    assert figures["robustness.json › cells › phantom3/interference-moved › ours"].paper["success_rate"] == "60% (Table I)"
    assert 'id="figures"' in text and "0 PPO steps" in text
    ok = sum(r.success for r in results)
    assert f"{ok / len(results):.1%}" in text  # the summary's success rate, as summarize computed it
    assert text.count('<tr class="ok">') == ok and text.count('<tr class="fail">') == len(results) - ok
    assert text.count("<video ") == 2 and text.count("data:video/mp4;base64,") == 2  # embedded: the page stands alone
    assert "Learning curves: runs/ours/curves.csv" in text and "Force over time: traces.csv" in text
    assert text.count('<img class="plot"') == 4  # force over time, success over episodes, reward and success curves
    assert "http://" not in text and "https://" not in text  # nothing from the network


def test_videos_past_the_media_budget_are_linked_not_embedded(tmp_path):
    _run_folder(tmp_path, episodes=3, videos=2, noisy=True)
    video = (tmp_path / "episode_0.mp4").stat().st_size
    assert video > 500_000
    budget = int(video * 4 / 3 * 1.5)  # the plots (~0.1 MB) and one video fit, the second does not
    text = write_report(tmp_path, tmp_path / "page" / "r.html", max_bytes=budget).read_text()
    assert text.count("data:video/mp4;base64,") == 1 and 'src="../episode_1.mp4"' in text and "past the page" in text


def test_a_large_folder_draws_a_few_sections_of_each_kind_and_names_the_rest(tmp_path, monkeypatch):
    import sonobot.report as report

    monkeypatch.setattr(report, "MAX_SECTIONS", 2)
    for k in range(4):
        _run_folder(tmp_path / f"cell_{k}", episodes=3, videos=0)
    text = write_report(tmp_path).read_text()
    assert text.count("<h2>Episodes: ") == 2 and text.count('<img class="plot"') == 4  # 2 force traces, 2 success plots
    assert "2 more episode files not drawn: cell_2/episodes.csv, cell_3/episodes.csv" in text
    assert text.count("<td>cell_") == 4  # every summary is a row of the table of figures, drawn or not


def test_a_hundred_episode_evaluation_makes_a_small_page_quickly(tmp_path):
    _run_folder(tmp_path, episodes=100, videos=3, steps=200)
    t0 = time.perf_counter()
    page = write_report(tmp_path)
    seconds = time.perf_counter() - t0
    assert page.stat().st_size <= 20_000_000 and page.read_text().count("<tr class=") == 100
    assert seconds < 30  # the target is 10 s; a loaded test machine gets slack


def test_bad_input_is_refused_with_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="is not a folder"):
        write_report(tmp_path / "missing")
    proc = subprocess.run([sys.executable, "-m", "sonobot.cli", "report", str(tmp_path / "missing")], capture_output=True, text=True)
    assert proc.returncode == 2 and "is not a folder" in proc.stderr


CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]


def test_a_real_browser_shows_the_table_and_loads_every_image_and_video(tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium): the page is not checked in a browser")
    _run_folder(tmp_path / "run", episodes=5, videos=2)
    page = write_report(tmp_path / "run")
    proc = subprocess.run([browser, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000",
                           "--dump-dom", page.resolve().as_uri()], capture_output=True, text=True, timeout=120)
    dom = proc.stdout
    assert proc.returncode == 0 and '<table id="figures">' in dom, proc.stderr[-2000:]
    assert "policy alone" in dom and dom.count('<tr class="') == 5
    # the page's own check, run by the browser after loading: every image decoded, every video's metadata read
    assert 'data-media="2/2 images, 2/2 videos"' in dom, dom[:300]
