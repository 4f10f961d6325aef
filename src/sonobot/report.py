"""``sonobot report DIR``: one static HTML page of what a run folder holds, to look at in a browser.

DIR is the output of ``sonobot evaluate --out``, ``sonobot demo`` or an experiment (``results/…``),
or a training run folder. The page (``DIR/report.html`` unless ``--out``) needs no server and no
network: plots and videos are embedded in it as data URIs up to ``--max-mb`` in all, and any
video past that budget is linked by its path relative to the page. It shows

- the table of figures: every summary in the folder's JSON files (objects with a
  ``success_rate``), labelled by what acted (policy alone, policy + assists, privileged
  controller, baseline), with the paper's figure beside ours where the paper has one
  (Table I per cell, Table II's 93 %, the efficiency 93.7 ± 1.9 % and the force 11.9 ± 1.7 N);
- per-episode rows (success, time to image, efficiency, force) of every episode CSV;
- force over time (``traces.csv``), success over episodes, and the learning curves of
  training runs (``curves.csv``, ``progress.csv``), drawn by :mod:`sonobot.viz.plots`;
- the videos (``*.mp4``, ``*.gif``) and the folder's own plots (``*.png``).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sonobot.viz.record import PRIVILEGED, SUMMARY_FILE, TRACES_FILE

MAX_DEPTH = 3
"""Sub-folder levels of DIR searched for files."""
MAX_FIGURE_ROWS = 300
"""Rows of the table of figures, at most (the rest are counted, not shown)."""
MAX_EPISODE_ROWS = 500
"""Per-episode rows shown per CSV, at most."""
MAX_SECTIONS = 20
"""Sections of one kind (force traces, episode files, training logs) drawn, at most; the rest are named."""
PLOT_BYTES = 150_000
"""Budget a plot needs left before it is drawn (a plot is 30-60 kB as base64)."""
ASSISTS = ("us_search", "us_centre", "ease_press", "across_gain")
"""Summary keys naming the assists that finished a policy's command (set: the assist was on)."""

PAPER_EFFICIENCY = (0.937, 0.019)
"""The paper's efficiency index, mean ± std over 100 simulated trials (Section III-B)."""
PAPER_FORCE_N = (11.9, 1.7)
"""The paper's normal force while imaging, mean ± std (N; real phantom, Fig. 7)."""
PAPER_TABLE_I: dict[tuple[str, str], tuple[float, float, float]] = {
    ("ours", "static"): (1.0, 0.9, 0.9), ("ours", "interference-static"): (0.8, 0.9, 0.7),
    ("ours", "moved"): (0.8, 0.8, 0.7), ("ours", "interference-moved"): (0.7, 0.6, 0.6),
    ("baseline", "static"): (0.8, 0.7, 0.7), ("baseline", "interference-static"): (0.6, 0.5, 0.6),
}
"""The paper's Table I (real system): success rate on phantoms 1-3 by (method, condition), in
the condition names of :mod:`sonobot.experiments.robustness` ("baseline": the N35 system)."""


@dataclass
class Figure:
    """One row of the table of figures."""

    source: str
    """File and key path the summary came from."""
    label: str
    """What acted: policy alone, policy + assists, privileged controller, baseline."""
    made: str
    """How the policy was made, where the summary says."""
    s: dict
    """The summary (sonobot.evaluation.summarize's keys)."""
    paper: dict = field(default_factory=dict)
    """The paper's figures for this row: success_rate, efficiency, force (text)."""


def add_arguments(parser) -> None:
    parser.add_argument("dir", metavar="DIR", help="output folder of `sonobot evaluate --out`, `sonobot demo`, an experiment or a training run")
    parser.add_argument("--out", metavar="FILE", default=None, help="the page to write (default DIR/report.html)")
    parser.add_argument("--max-mb", type=float, default=20.0, help="most MB of media embedded in the page; videos past it are linked (default 20)")


def run(args) -> int:
    t0 = time.perf_counter()
    path = write_report(args.dir, args.out, max_bytes=int(args.max_mb * 1e6))
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB) in {time.perf_counter() - t0:.1f} s")
    return 0


# ---------------------------------------------------------------- reading the folder
def _files(root: Path, pattern: str) -> list[Path]:
    """Files matching `pattern` in `root` and up to MAX_DEPTH folders below it, sorted."""
    return sorted(p for p in root.rglob(pattern) if p.is_file() and len(p.relative_to(root).parts) <= MAX_DEPTH + 1)


def _label(s: dict, keys: list[str], file: Path) -> str:
    """What acted in summary `s` found under `keys` of `file`."""
    if isinstance(s.get("label"), str):
        return s["label"]
    if "baseline" in keys:
        return "scene-reconstruction baseline"
    if "scripted" in file.stem or "privileged" in keys:
        return PRIVILEGED
    on = [a for a in ASSISTS if s.get(a)]
    return f"policy + assists ({', '.join(on)})" if on else "policy"


def _paper(label: str, keys: list[str]) -> dict:
    """The paper's figures for a row (empty for what the paper did not run)."""
    method = "baseline" if "baseline" in label else "ours" if label.startswith("policy") else None
    if method is None:
        return {}
    cell = next((k for k in keys if "/" in k), None)
    if cell is not None:
        phantom, _, condition = cell.partition("/")
        row = PAPER_TABLE_I.get((method, condition))
        index = {"phantom1": 0, "phantom2": 1, "phantom3": 2}.get(phantom)
        return {"success_rate": f"{row[index]:.0%} (Table I)"} if row and index is not None else {}
    if method == "baseline":
        return {}
    from sonobot.experiments.pipelines import PAPER_TABLE_II

    return {"success_rate": f"{PAPER_TABLE_II['ours']:.0%} (Table II)",
            "efficiency": f"{PAPER_EFFICIENCY[0]:.1%} ± {PAPER_EFFICIENCY[1]:.1%}",
            "force": f"{PAPER_FORCE_N[0]} ± {PAPER_FORCE_N[1]} N (real)"}


def _made(policy) -> str:
    """'policy PATH (how it was made)' of a policy folder a results file names ('' for none); how
    it was made where its run.json is still at PATH (relative paths: from the working directory)."""
    if not policy:
        return ""
    from sonobot.agents.provenance import describe_folder

    try:
        return f"policy {policy} ({describe_folder(policy)})"
    except ValueError:  # moved, deleted or of another format
        return f"policy {policy}"


def find_figures(root: Path) -> list[Figure]:
    """Every summary (a JSON object with a ``success_rate``) in the folder's JSON files; the
    policy and assists an enclosing object names (an experiment's settings) go with the summaries inside it."""
    figures: list[Figure] = []

    def walk(obj, keys: list[str], file: Path, context: dict) -> None:
        if not isinstance(obj, dict):
            return
        context = {**context, **{k: obj[k] for k in (*ASSISTS, "policy", "made") if k in obj}}  # an experiment's settings
        if isinstance(obj.get("success_rate"), (int, float)):
            label = _label(context | obj, keys, file)
            made = (context.get("made") or _made(context.get("policy"))) if label.startswith("policy") else ""
            source = str(file.relative_to(root)) + "".join(f" › {k}" for k in keys)
            figures.append(Figure(source, label, str(made), obj, _paper(label, keys)))
            return
        for k, v in obj.items():
            walk(v, keys + [str(k)], file, context)

    for file in _files(root, "*.json"):
        try:
            walk(json.loads(file.read_text()), [], file, {})
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            continue  # not a results file
    return figures


def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _float(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _true(v) -> bool:
    return str(v).strip().lower() in ("true", "1", "1.0", "yes")


# ---------------------------------------------------------------- the page
class Media:
    """Embeds files and plots as data URIs while the page stays within `max_bytes`."""

    TYPES = {".png": "image/png", ".gif": "image/gif", ".mp4": "video/mp4"}

    def __init__(self, page: Path, max_bytes: int) -> None:
        self.page, self.left = page, max_bytes
        self.parts: list[str] = []

    def add(self, *parts: str) -> None:
        """Append parts of the page (their size counts against the budget too)."""
        self.parts += parts
        self.left -= sum(len(p) for p in parts)

    def uri(self, data: bytes, kind: str) -> str | None:
        """A data URI of `data` (a MIME type `kind`), or None past the budget."""
        size = 4 * len(data) // 3 + 64
        if size > self.left:
            return None
        self.left -= size
        return f"data:{kind};base64," + base64.b64encode(data).decode("ascii")

    def file(self, path: Path) -> tuple[str, bool]:
        """(src, embedded) of a file: its data URI, or its path relative to the page."""
        uri = self.uri(path.read_bytes(), self.TYPES[path.suffix.lower()])
        if uri is not None:
            return uri, True
        return Path(os.path.relpath(path.resolve(), self.page.parent.resolve())).as_posix(), False

    def plot(self, draw, *args, **kwargs) -> str:
        """An <img> of a plot drawn by `draw(buffer, *args, **kwargs)` (sonobot.viz.plots); nothing
        (and no time spent drawing) once the budget is too low for one."""
        if self.left < PLOT_BYTES:
            return ""
        buf = io.BytesIO()
        draw(buf, *args, **kwargs)
        uri = self.uri(buf.getvalue(), "image/png")
        return f'<img class="plot" alt="{html.escape(kwargs.get("title", "plot"))}" src="{uri}">' if uri else ""


def _fmt(v, pct: bool = False, unit: str = "") -> str:
    f = _float(v)
    if not np.isfinite(f):
        return "—"
    return f"{f:.1%}" if pct else f"{f:.2f}{unit}"


def _figures_table(figures: list[Figure]) -> str:
    head = ("what acted", "how it was made", "source", "episodes", "success", "paper", "efficiency", "paper",
            "time to image (s)", "force while imaging (N)", "paper", "safety stops")
    rows = []
    for f in figures[:MAX_FIGURE_ROWS]:
        s, p = f.s, f.paper
        force = f"{_fmt(s.get('force_mean'))} ± {_fmt(s.get('force_std'))}" if s.get("force_mean") is not None else "—"
        cells = (f.label, f.made or "—", f.source, s.get("episodes", "—"), _fmt(s.get("success_rate"), pct=True),
                 p.get("success_rate", "—"), _fmt(s.get("efficiency_mean"), pct=True), p.get("efficiency", "—"),
                 _fmt(s.get("time_to_image_s")), force, p.get("force", "—"), s.get("safety_violations", "—"))
        rows.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    more = f"<p>{len(figures) - MAX_FIGURE_ROWS} more summaries not shown.</p>" if len(figures) > MAX_FIGURE_ROWS else ""
    return ('<table id="figures"><thead><tr>' + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>" + more)


def _episodes_table(rows: list[dict], videos: dict[str, str]) -> str:
    head = ("episode", "seed", "phantom", "success", "time to image (s)", "efficiency", "force (N)", "safety", "video")
    out = []
    for k, r in enumerate(rows[:MAX_EPISODE_ROWS]):
        ok = _true(r.get("success"))
        video = r.get("video") or ""
        link = f'<a href="#{videos[video]}">{html.escape(video)}</a>' if video in videos else html.escape(video)
        cells = (k, r.get("seed", ""), r.get("phantom", ""), "yes" if ok else "no", _fmt(r.get("time_to_image_s")),
                 _fmt(r.get("efficiency"), pct=True), f"{_fmt(r.get('force_mean'))} ± {_fmt(r.get('force_std'))}",
                 r.get("safety_violation") or "ok")
        out.append(f'<tr class="{"ok" if ok else "fail"}">' + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells)
                   + f"<td>{link}</td></tr>")
    return ('<table class="episodes"><thead><tr>' + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead><tbody>"
            + "".join(out) + "</tbody></table>")


def _trace_plot(media: Media, path: Path, title: str) -> str:
    from sonobot.viz.plots import force_plot

    episodes: dict[str, list[dict]] = {}
    for row in _read_csv(path):
        episodes.setdefault(row["episode"], []).append(row)
    times = [np.array([_float(r["time_s"]) for r in e]) for e in episodes.values()]
    forces = [np.array([_float(r["normal_force_n"]) for r in e]) for e in episodes.values()]
    desired = [np.array([_float(r["desired_force_n"]) for r in e]) for e in episodes.values()]
    return media.plot(force_plot, times, forces, desired, title=title)


def _curves(path: Path) -> tuple[dict, dict]:
    """({name: (steps, reward)}, {name: (steps, success)}) of a curves.csv or progress.csv."""
    from sonobot.viz.plots import rolling_mean

    rows = _read_csv(path)
    if not rows:
        return {}, {}
    if path.name == "curves.csv":
        steps = np.array([_float(r["timesteps"]) for r in rows])
        window = max(1, len(rows) // 20)
        return ({"episode reward (rolling mean)": (steps, rolling_mean([_float(r["episode_reward"]) for r in rows], window))},
                {"success (rolling mean)": (steps, rolling_mean([_float(r["success"]) for r in rows], window))})
    steps = np.array([_float(r.get("time/total_timesteps")) for r in rows])
    reward, success = {}, {}
    for key in rows[0]:
        values = np.array([_float(r.get(key)) for r in rows])
        keep = np.isfinite(values) & np.isfinite(steps)
        if keep.sum() < 2:
            continue
        if key.endswith("ep_rew_mean"):
            reward[key] = (steps[keep], values[keep])
        elif "success" in key:
            success[key] = (steps[keep], values[keep])
    return reward, success


STYLE = """body{font-family:system-ui,sans-serif;margin:24px;color:#222;max-width:1500px}
table{border-collapse:collapse;font-size:13px;margin:8px 0 20px}th,td{border:1px solid #ccc;padding:3px 7px;text-align:left}
th{background:#eee}tr.fail td{background:#fdecec}tr.ok td:nth-child(4){color:#176b2c}
img.plot{max-width:760px;display:block;margin:6px 0}video,img.media{max-width:100%;display:block;margin:6px 0 18px}
.note{color:#666;font-size:13px}details{margin:6px 0 16px}"""

CHECK = """<script>
// set data-media on <body>: how many images and videos have loaded (read by tests/test_report.py)
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images), vids = Array.prototype.slice.call(document.querySelectorAll('video'));
  function check() {
    var i = imgs.filter(function (m) { return m.complete && m.naturalWidth > 0; }).length;
    var v = vids.filter(function (m) { return m.readyState >= 1 && m.videoWidth > 0; }).length;
    document.body.setAttribute('data-media', i + '/' + imgs.length + ' images, ' + v + '/' + vids.length + ' videos');
    if (v < vids.length) setTimeout(check, 100);
  }
  vids.forEach(function (m) { m.addEventListener('loadedmetadata', check); });
  check();
});
</script>"""


def _capped(add, items: list, what: str, root: Path) -> list:
    """The first MAX_SECTIONS of `items` (paths in `root`, or tuples starting with one); a note
    naming the rest is added to the page."""
    if len(items) > MAX_SECTIONS:
        rest = ", ".join(html.escape(str((i[0] if isinstance(i, tuple) else i).relative_to(root))) for i in items[MAX_SECTIONS:])
        add(f'<p class="note">{len(items) - MAX_SECTIONS} more {what} not drawn: {rest}</p>')
    return items[:MAX_SECTIONS]


def write_report(folder: str | Path, out: str | Path | None = None, max_bytes: int = 20_000_000) -> Path:
    """Write the report of `folder` (to `out`, default folder/report.html); returns its path."""
    from sonobot.viz.plots import learning_curve_plot, success_plot

    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"report: {root} is not a folder (give the output folder of sonobot evaluate --out, demo or an experiment)")
    if max_bytes < 0:
        raise ValueError(f"report: --max-mb must be >= 0, got {max_bytes / 1e6}")
    page = Path(out) if out else root / "report.html"
    media = Media(page, max_bytes)
    figures = find_figures(root)
    add = media.add
    add(f"<h1>sonobot report: {html.escape(root.resolve().name)}</h1>",
        f'<p class="note">{html.escape(str(root.resolve()))}, written {time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}'
        " by <code>sonobot report</code>; the paper's figures are from its Tables I-II, Section III-B and Fig. 7.</p>",
        "<h2>Figures</h2>", _figures_table(figures) if figures else "<p>No summaries (JSON with a success_rate) found.</p>")
    videos = {p: f"video-{k}" for k, p in enumerate(_files(root, "*.mp4") + _files(root, "*.gif"))}
    names = {p.name: vid for p, vid in videos.items()}
    for path in _capped(add, _files(root, TRACES_FILE), "force traces", root):
        add(f"<h2>Force over time: {html.escape(str(path.relative_to(root)))}</h2>",
            _trace_plot(media, path, f"normal force of every episode ({path.relative_to(root)})"))
    episode_files = [(p, rows) for p in _files(root, "*.csv") if p.name not in (TRACES_FILE, "curves.csv", "progress.csv")
                     for rows in [_read_csv(p)] if rows and "success" in rows[0]]
    for path, rows in _capped(add, episode_files, "episode files", root):
        where = html.escape(str(path.relative_to(root)))
        ok = [_true(r["success"]) for r in rows]
        add(f"<h2>Episodes: {where}</h2>", media.plot(success_plot, ok, title=f"success over episodes ({where})"),
            f"<details open><summary>{len(rows)} episodes, {sum(ok)} successes"
            f"{f', the first {MAX_EPISODE_ROWS} shown' if len(rows) > MAX_EPISODE_ROWS else ''}</summary>",
            _episodes_table(rows, names if (path.parent / SUMMARY_FILE).exists() else {}), "</details>")
    for path in _capped(add, _files(root, "curves.csv") + _files(root, "progress.csv"), "training logs", root):
        reward, success = _curves(path)
        where = str(path.relative_to(root))
        if reward or success:
            add(f"<h2>Learning curves: {html.escape(where)}</h2>")
        for curves, ylabel in ((reward, "episode reward"), (success, "success rate")):
            if curves:
                add(media.plot(learning_curve_plot, curves, title=where, ylabel=ylabel))
    if videos:
        add("<h2>Videos</h2>")
    for path, vid in videos.items():
        src, embedded = media.file(path)
        note = "" if embedded else ' <span class="note">(linked: past the page\'s media budget)</span>'
        tag = (f'<video id="{vid}" controls muted preload="metadata" src="{src}"></video>' if path.suffix == ".mp4"
               else f'<img id="{vid}" class="media" alt="{html.escape(path.name)}" src="{src}">')
        add(f"<h3>{html.escape(str(path.relative_to(root)))}{note}</h3>", tag)
    pngs = _files(root, "*.png")
    if pngs:
        add("<h2>Plots in the folder</h2>")
    for path in pngs:
        src, _ = media.file(path)
        add(f"<h3>{html.escape(str(path.relative_to(root)))}</h3>", f'<img class="media" alt="{html.escape(path.name)}" src="{src}">')
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text(f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>sonobot report: {html.escape(root.name)}</title>'
                    f"<style>{STYLE}</style>{CHECK}</head><body>\n" + "\n".join(media.parts) + "\n</body></html>\n")
    return page
