"""``sonobot reproduce NAME [--quick]``: one reported figure or table, regenerated from its config file.

Each reported figure or table has a file ``configs/NAME.toml``: the settings of one experiment
(``sonobot experiment EXPERIMENT``, the keys of its ``--config``) and a ``[reproduce]`` table:

- ``experiment``: the experiment command that makes it;
- ``title``, ``paper`` (what the paper reports there) and ``produced_by``: what acts in it, one of
  :data:`PRODUCERS` ("policy alone", "+ assists", "privileged controller", "imitation warm start",
  or "PPO" for policies trained here by reinforcement learning, "simulator" for images alone and
  "state representation" for what an SR model encodes);
- ``quick``: the settings that ``--quick`` replaces (a tiny budget, for tests and smoke runs);
- ``[[reproduce.before]]`` (optional): ``sonobot`` commands to run first (e.g. building a policy),
  each with what it ``makes`` (skipped when that exists), optionally its ``quick`` arguments and
  ``resume_if``, a path whose existence makes the step run again with ``--resume``;
  ``{runs}`` stands for the config's runs folder, runs/NAME/ (runs/NAME-quick/ with ``--quick``), ``{repo}``
  for the repository (its configs/ and src/, from any working directory).

It writes ``results/NAME/``: the experiment's JSON, CSV and PNG, ``config.toml`` (the settings
it ran with: ``sonobot experiment EXPERIMENT --config results/NAME/config.toml`` runs it again),
``table.md`` (the Markdown table of :data:`TABLES`) and ``manifest.json`` (commit, config,
command, seeds, machine, wall time). ``sonobot reproduce --docs`` writes ``docs/results.md`` from
``results/*/`` and the paper's numbers.
"""

from __future__ import annotations

import importlib
import json
import shlex
import subprocess
import tempfile
import time
from dataclasses import dataclass, field, fields
from pathlib import Path

from sonobot import config as cf

ROOT = Path(__file__).resolve().parents[2]
"""The repository (``configs/``, ``results/`` and ``docs/`` lie in it)."""
CONFIG_DIR = ROOT / "configs"
PRODUCERS = ("policy alone", "+ assists", "privileged controller", "imitation warm start", "PPO", "simulator", "state representation")
"""What may have produced a figure (``produced_by`` holds one or more, joined by ", ")."""
ARCHIVE_COMMIT = "5b3b19c"
"""The last commit whose results/ holds the session folders and scripts (git history keeps them)."""


@dataclass(frozen=True)
class Step:
    """A ``sonobot`` command to run before the experiment (``[[reproduce.before]]``)."""

    command: tuple[str, ...]
    """Its arguments after ``sonobot`` (``{runs}`` is the config's runs folder, runs/NAME/)."""
    makes: str
    """What it writes (``{runs}`` as above): the step is skipped when that exists."""
    quick: tuple[str, ...] = ()
    """Its arguments under --quick (empty: the same as without)."""
    resume_if: str = ""
    """A path (``{runs}`` as above) whose existence means the step stopped part-way (the warm_start/
    progress folder of a ``sonobot train`` run): it then runs again with ``--resume``, so a chain longer
    than a session goes on."""


@dataclass(frozen=True)
class Reproduction:
    """The ``[reproduce]`` table of a config file."""

    experiment: str
    """The ``sonobot experiment`` that makes the figure or table."""
    title: str
    """Heading in docs/results.md."""
    produced_by: str
    """What acts in it (see PRODUCERS), e.g. "imitation warm start, + assists"."""
    paper: str = ""
    """What the paper reports there (its table or figure and numbers), for the side-by-side."""
    quick: dict = field(default_factory=dict)
    """Settings that --quick replaces: a tiny budget."""
    before: tuple[Step, ...] = ()
    """``sonobot`` commands to run first (e.g. building a policy), each skipped when what it makes exists."""
    order: int = 100
    """Place in docs/results.md (low first)."""
    runs: str = ""
    """The folder under --runs of its runs and caches (empty: the config's name); configs naming one
    folder share what they cache there (e.g. the privileged controller's episodes of two policies)."""

    def __post_init__(self) -> None:
        from sonobot.cli import EXPERIMENTS

        if self.experiment not in EXPERIMENTS:
            raise ValueError(f"experiment {self.experiment!r} is not one of {sorted(EXPERIMENTS)}")
        bad = [p.strip() for p in self.produced_by.split(",") if p.strip() not in PRODUCERS]
        if bad:
            raise ValueError(f"produced_by: {bad} not among {list(PRODUCERS)}")


def add_arguments(parser) -> None:
    parser.add_argument("name", nargs="?", help="a config under configs/ (e.g. force_tracking) or a .toml file")
    parser.add_argument("--quick", action="store_true", help="the config's tiny budget ([reproduce.quick])")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="set_",
                        help="override one of the experiment's settings (repeatable)")
    parser.add_argument("--results", default="results", help="folder of the results/NAME/ folders (default: results)")
    parser.add_argument("--runs", default="runs", help="folder of training runs and caches, runs/NAME/ (default: runs)")
    parser.add_argument("--list", action="store_true", help="list the configs and what each produces")
    parser.add_argument("--docs", nargs="?", const="docs/results.md", default=None, metavar="FILE",
                        help="write docs/results.md (or FILE) from results/*/ and the paper's numbers")


def config_path(name: str) -> Path:
    """configs/NAME.toml, or `name` itself if it is a .toml file; ValueError listing the names otherwise."""
    path = Path(name) if name.endswith(".toml") else CONFIG_DIR / f"{name}.toml"
    if not path.is_file():
        raise ValueError(f"no config {name!r}: {path} does not exist (configs: {', '.join(names())})")
    return path


def names() -> list[str]:
    """The config names under configs/, in docs order."""
    return sorted((p.stem for p in CONFIG_DIR.glob("*.toml")), key=lambda n: (read(config_path(n))[0].order, n))


def read(path: Path) -> tuple[Reproduction, dict]:
    """(the [reproduce] table, the experiment's settings) of a config file."""
    data = cf.read_toml(path)
    if cf.RESERVED_TABLE not in data:
        raise ValueError(f"{path}: no [{cf.RESERVED_TABLE}] table (experiment, title, produced_by)")
    try:
        meta = cf.from_dict(Reproduction, data.pop(cf.RESERVED_TABLE), prefix=f"{cf.RESERVED_TABLE}.")
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    return meta, data


def experiment_parser(experiment: str):
    """The argparse parser of ``sonobot experiment EXPERIMENT``."""
    from sonobot.cli import build_parser

    return build_parser(["experiment", experiment])


def settings(name: str, quick: bool, sets: list[str], results: Path, runs: Path) -> tuple[Reproduction, dict, Path]:
    """(meta, the experiment's settings, its results folder): the file's, --quick's, then --set,
    with every output path in results/NAME/, every run or cache folder in runs/NAME/ (runs/NAME-quick/ with
    --quick) and ``{runs}`` in a setting replaced by that folder."""
    path = config_path(name)
    stem = path.stem
    meta, data = read(path)
    if quick:
        data = cf.merge(data, meta.quick)
    data = cf.merge(data, cf.nest({k: cf.parse_value(v) for k, v in (cf.split_assignment(s) for s in sets)}))
    mine = runs_folder(meta, stem, quick, runs)
    data = {k: _runs(v, mine) for k, v in data.items()}
    out = results / stem
    cls = experiment_config_class(meta.experiment)
    defaults = {f.name: f.default for f in fields(cls)}
    for key, default in defaults.items():
        if key == "out_dir":
            data[key] = str(out)
        elif key in ("json", "out"):
            data[key] = str(out / Path(default).name)
        elif key in ("root", "cache_dir"):
            data[key] = str(mine)
    return meta, data, out


def runs_folder(meta: Reproduction, stem: str, quick: bool, runs: Path) -> Path:
    """runs/NAME/ of a config (NAME: its [reproduce] runs, else its name), runs/NAME-quick/ with --quick."""
    name = meta.runs or stem
    return runs / (f"{name}-quick" if quick else name)


def _runs(value, folder: Path):
    """`value` with ``{runs}`` replaced by `folder` and ``{repo}`` by the repository (in strings and lists of strings)."""
    if isinstance(value, str):
        return value.replace("{runs}", str(folder)).replace("{repo}", str(ROOT))
    if isinstance(value, list):
        return [_runs(v, folder) for v in value]
    return value


def experiment_config_class(experiment: str):
    """The Config dataclass of an experiment's options (``Config`` of its module)."""
    from sonobot.cli import EXPERIMENTS

    return importlib.import_module(EXPERIMENTS[experiment]).Config


def write_config(experiment: str, data: dict, path: Path) -> Path:
    """The settings as a commented TOML file: those the experiment's Config declares, checked
    (ValueError naming a bad key), under their docstrings; the options set by name after them."""
    cls = experiment_config_class(experiment)
    own = {f.name for f in fields(cls)}
    extras = {k: v for k, v in data.items() if k not in own}
    checked = cf.from_dict(cls, {k: v for k, v in data.items() if k in own})
    text = f"# Settings of `sonobot experiment {experiment}` (written by sonobot reproduce).\n"
    text += "".join(f"# an option of the command line, set by its name\n{k} = {cf.toml_value(v, k)}\n" for k, v in extras.items())
    text += cf.to_toml(checked)  # its [tables] last, after every top-level key
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def git_commit() -> str:
    """HEAD's hash, with "+dirty" if the work tree differs from it ("unknown" outside git)."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "src", "configs"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def seeds(data: dict) -> dict:
    """The settings that seed something (keys with "seed" in them)."""
    return {k: v for k, v in data.items() if "seed" in k}


def reproduce(name: str, quick: bool = False, sets: list[str] | None = None, results: Path | str = "results",
              runs: Path | str = "runs") -> Path:
    """Run one config end to end; returns results/NAME/ (`results` and `runs` relative to the working directory, as
    the experiments' own defaults: run it from the repository)."""
    from sonobot.cli import main

    from sonobot.utils.timing import machine, write_json

    results, runs = Path(results), Path(runs)
    commit = git_commit()  # the code as the run starts
    meta, data, out = settings(name, quick, list(sets or []), results, runs)
    cfg_file = out / "config.toml"
    with tempfile.TemporaryDirectory() as tmp:  # every key and value checked before anything is written or run
        checked = Path(tmp) / "config.toml"
        write_config(meta.experiment, data, checked)
        experiment_argv = ["experiment", meta.experiment, "--config", str(cfg_file)]
        args = experiment_parser(meta.experiment).parse_args(["experiment", meta.experiment, "--config", str(checked)])
        cf.config_from_args(args)
        text = checked.read_text()
    t0 = time.perf_counter()
    mine = runs_folder(meta, Path(name).stem, quick, runs)
    for step in meta.before:
        argv = _runs(list(step.quick if quick and step.quick else step.command), mine)
        if Path(_runs(step.makes, mine)).exists():
            continue
        if step.resume_if and Path(_runs(step.resume_if, mine)).exists():
            argv.append("--resume")
        print("sonobot " + shlex.join(argv))
        if main(argv) != 0:
            raise ValueError(f"{name}: `sonobot {shlex.join(argv)}` (reproduce.before) failed")
    code = int(importlib.import_module(args._module).run(args) or 0)
    if code != 0:
        raise ValueError(f"{name}: sonobot {shlex.join(experiment_argv)} returned {code}")
    cfg_file.parent.mkdir(parents=True, exist_ok=True)  # written once the run has ended: a stopped one leaves no config
    cfg_file.write_text(text)
    table = TABLES.get(meta.experiment, lambda _: "")(out)
    budget = " Quick budget (--quick)." if quick else ""
    budget += f" Settings changed from the config: {', '.join(sets)}." if sets else ""
    (out / "table.md").write_text(f"# {meta.title}\n\nProduced by: {meta.produced_by}.{budget}\n\n{table}")
    command = "sonobot reproduce " + shlex.join([Path(name).stem if not name.endswith(".toml") else name]
                                                 + (["--quick"] if quick else []) + [a for s in sets or [] for a in ("--set", s)])
    from sonobot.agents.policy import DEFAULT_POLICY

    write_json(out / "manifest.json", {
        "name": Path(name).stem, "title": meta.title, "produced_by": meta.produced_by, "quick": quick, "sets": list(sets or []),
        "commit": commit, "command": command, "experiment_command": f"sonobot experiment {meta.experiment} --config {cfg_file.name}",
        "before": [list(b.command) for b in meta.before], "config": data, "seeds": seeds(data), "machine": machine(),
        "wall_s": round(time.perf_counter() - t0, 1), "date": time.strftime("%Y-%m-%d", time.gmtime()),
        "default_policy": DEFAULT_POLICY})
    print(f"wrote {out}/ (manifest.json, config.toml, table.md)")
    return out


def _budget(manifest: dict) -> str:
    """How a result's budget compares with its config's: quick, reduced (by --set, named) or full."""
    if manifest["quick"]:
        return "quick"
    sets = manifest.get("sets") or []
    return f"reduced ({', '.join('--set ' + s for s in sets)})" if sets else "full"


def run(args) -> int:
    if args.list:
        for n in names():
            meta, _ = read(config_path(n))
            print(f"{n:<16} {meta.experiment:<15} {meta.produced_by:<36} {meta.title}")
        return 0
    if args.docs:
        path = Path(args.docs)
        path.write_text(results_markdown(Path(args.results)))
        print(f"wrote {path}")
        return 0
    if not args.name:
        raise ValueError(f"give a config NAME ({', '.join(names())}), --list or --docs")
    reproduce(args.name, args.quick, args.set_, args.results, args.runs)
    return 0


# ---------------------------------------------------------------------------- Markdown tables


def _pct(v) -> str:
    return "—" if v is None else f"{100 * v:.0f}%"


def _num(v, fmt: str = ".2f") -> str:
    return "—" if v is None else format(v, fmt)


def _table(head: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _in_progress(runs: Path, name: str, data: dict) -> str:
    """What `runs` (results/runs/) holds of a ppo-runs study not finished yet: each run's latest checkpoint
    (its run folders lie in `runs`, or in runs/NAME/ where the config's ``run_dirs`` is ``{runs}``)."""
    if not isinstance(data.get("name"), str) or not isinstance(data.get("seeds"), list):
        return ""
    from sonobot.agents.rundir import run_folder

    base = runs / name if data.get("run_dirs") == "{runs}" else runs
    latest = [run_folder(base, data["name"], seed) / "checkpoints" / "latest" for seed in data["seeds"]]
    parts = [f"`{m.parent.parent.relative_to(runs)}` at step {m.read_text().strip().removeprefix('step_')}" for m in latest if m.exists()]
    return f" In progress (re-running resumes it): {', '.join(parts)} in results/runs/." if parts else ""


def _load(folder: Path, file: str) -> dict | None:
    path = folder / file
    return json.loads(path.read_text()) if path.exists() else None


def _policy(folder: Path) -> str:
    """The policy setting a results folder ran with (its config.toml; none: the default shipped one
    when it ran, as its manifest records it, or before the manifest is written the default now)."""
    from sonobot.agents.policy import policy_label

    path = folder / "config.toml"
    manifest = _load(folder, "manifest.json") or {}
    return policy_label(cf.read_toml(path).get("policy") if path.exists() else None, manifest.get("default_policy"))


def table_force_tracking(folder: Path) -> str:
    s = _load(folder, "force_tracking.json")
    if s is None:
        return ""
    paper = s.get("paper", {})
    rows = [[case, f"{c['mean']:.2f} ± {c['std']:.2f}", _num(c["rms_error"]), f"{100 * c['overshoot']:.1f}%", _num(c["settle_s"]),
             _num(c["max_force"]), _num(c.get("phase_lag_deg"), ".1f"), paper.get(case, "—"), c["runs"]]
            for case, c in s.items() if isinstance(c, dict) and "mean" in c]
    return (f"Command {s['command_n']:g} N, {s['seconds_per_run']:g} s per run, seed {s['seed']}.\n\n"
            + _table(["case", "Fz (N)", "RMS err (N)", "overshoot", "settle (s)", "max (N)", "lag (deg)", "paper", "runs"], rows))


def table_scripted(folder: Path) -> str:
    s = _load(folder, "scripted.json")
    if s is None:
        return ""
    rows = [[k, _pct(c["success_rate"]), _num(c["efficiency_mean"]), _num(c["time_to_image_s"], ".1f"),
             f"{_num(c['force_mean'], '.1f')} ± {_num(c['force_std'], '.1f')}", c["safety_violations"], c["episodes"]]
            for k, c in s.items() if isinstance(c, dict) and "success_rate" in c]
    return f"Seeds {s['seed']}.. per case.\n\n" + _table(["phantom/motion", "success", "efficiency", "time (s)", "force (N)", "violations", "episodes"], rows)


PAPER_TABLE_I = {
    ("phantom1", "static"): (1.0, 0.8), ("phantom2", "static"): (0.9, 0.7), ("phantom3", "static"): (0.9, 0.7),
    ("phantom1", "interference-static"): (0.8, 0.6), ("phantom2", "interference-static"): (0.9, 0.5),
    ("phantom3", "interference-static"): (0.7, 0.6),
    ("phantom1", "moved"): (0.8, None), ("phantom2", "moved"): (0.8, None), ("phantom3", "moved"): (0.7, None),
    ("phantom1", "interference-moved"): (0.7, None), ("phantom2", "interference-moved"): (0.6, None),
    ("phantom3", "interference-moved"): (0.6, None),
}
"""The paper's Table I, (ours, N35 baseline) per (phantom, condition); 10 trials each; no spine, no moved baseline."""


def table_robustness(folder: Path) -> str:
    s = _load(folder, "robustness.json")
    if s is None:
        return ""
    from sonobot.experiments.robustness import CONDITIONS, PHANTOMS

    rows = []  # every cell that we ran or the paper reports, in the table's order
    for phantom in PHANTOMS:
        for cond in CONDITIONS:
            cell = s["cells"].get(f"{phantom}/{cond}")
            if cell is None and (phantom, cond) not in PAPER_TABLE_I:
                continue
            paper = PAPER_TABLE_I.get((phantom, cond), (None, None))
            ours, base = (cell or {}).get("ours", {}), (cell or {}).get("baseline", {})
            rows.append([phantom, cond, _pct(ours.get("success_rate")), _pct(base.get("success_rate")), _pct(paper[0]), _pct(paper[1])])
    return (f"{s['trials']} trials per cell from seed {s['seed']}; policy {_policy(folder)}; force frame {s.get('force_frame')}.\n\n"
            + _table(["phantom", "condition", "ours", "baseline", "paper: ours", "paper: N35"], rows))


def _seed_spread(arm: dict) -> str:
    """An arm's success rate, mean ± std over seeds."""
    return f"{_pct(arm['success_rate'])} ± {_pct(arm['success_rate_std'])}"


def _study(summary: dict) -> str:
    return f"{summary['study']['steps']} PPO steps, {summary['study']['seeds']} seeds"


def table_pipelines(folder: Path) -> str:
    s = _load(folder, "pipelines.json")
    if s is None:
        return ""
    rows = [[k, _seed_spread(c), _num(c["efficiency_mean"]), _pct(c["paper_success_rate"])]
            for k, c in s.items() if isinstance(c, dict) and "paper_success_rate" in c]
    return (f"{_study(s)}, {s['study']['episodes']} episodes from seed {s['study']['eval_seed']}.\n\n"
            + _table(["pipeline", "success", "efficiency", "paper (Table II)"], rows))


def table_f2d_vs_d2f(folder: Path) -> str:
    s = _load(folder, "f2d_vs_d2f.json")
    if s is None:
        return ""
    rows = [[k, _seed_spread(s[k]), _num(next((v for v in reversed(s[k]["reward_curve_mean"]) if v is not None), None), ".1f")]
            for k in ("f2d", "d2f")]
    return (f"{_study(s)}; F2D above D2F at every budget: {s['f2d_higher_reward_at_every_budget']}.\n\n"
            + _table(["arm", "success", "last reward bin"], rows))


def table_breathing(folder: Path) -> str:
    s = _load(folder, "breathing.json")
    if s is None:
        return ""
    rows = [[case, f"{_num(c['force_mean'])} ± {_num(c['force_std'])}", f"{c['episodes_imaging']}/{c['episodes']}", c["imaging_steps"],
             _num(c["force_max"]), c["paper"]] for case, c in s.items() if isinstance(c, dict) and "paper" in c]
    return (f"Policy {_policy(folder)}, {s['seconds']:g} s per episode, seeds from {s['seed']}.\n\n"
            + _table(["case", "Fz while imaging (N)", "episodes imaging", "imaging steps", "max (N)", "paper"], rows))


def table_spine(folder: Path) -> str:
    s = _load(folder, "spine.json")
    if s is None:
        return ""
    rows = [[k, _pct(c["success_rate"]), _pct(c["on_target_rate"]), _num(c["efficiency_mean"]), c["safety_violations"], c["episodes"]]
            for k, c in s.items() if isinstance(c, dict) and "on_target_rate" in c]
    return f"Policy {_policy(folder)}, seeds from {s['seed']}.\n\n" + _table(["policy", "success", "on the target vertebra", "efficiency", "violations", "episodes"], rows)


def table_sr_offset(folder: Path) -> str:
    s = _load(folder, "sr_offset.json")
    if s is None:
        return ""
    rows = []
    for r in s["results"]:
        yaw = r.get("yaw_probe") or {}
        rows.append([_repo_relative(r["checkpoint"]), _num(r["state_256"]["rmse_mm"]), _num(r["image_latent"]["rmse_mm"]), _num(r["reward_latent"]["rmse_mm"]),
                     _num(r["val_offset_rms_mm"]), _num((yaw.get("state_256") or {}).get("rmse_deg")), r["val_frames"]])
    return (f"Held-out frames of {', '.join(s['data'])}.\n\n"
            + _table(["SR model", "offset RMSE from the state (mm)", "from S^I", "from S^R", "offsets RMS (mm)", "yaw RMSE (deg)", "frames"], rows))


def _repo_relative(path: str) -> str:
    """`path` from the repository's src/ on (a checkout's or a worktree's), else as given."""
    head, sep, tail = str(path).rpartition("/src/")
    return f"src/{tail}" if sep else str(path)


def table_generalisation(folder: Path) -> str:
    s = _load(folder, "generalisation.json")
    if s is None:
        return ""
    from sonobot.experiments.generalisation import markdown_table

    p = s["policy"]
    bound = "at most " if p.get("imitation_steps_bound") else ""
    return (f"Policy {p['name']} alone ({p['ppo_steps']} PPO steps, imitation warm start of {p.get('imitation_episodes')} episodes, "
            f"{bound}{p['imitation_steps']} steps) beside the privileged controller, {s['episodes']} episodes per condition from seed "
            f"{s['seed']}.\n\n" + markdown_table(s))


def table_ppo_runs(folder: Path) -> str:
    s = _load(folder, "ppo_runs.json")
    if s is None:
        return ""
    w, t = s["warm_start"], s["target"]

    def row(name: str, f: dict, best=None, wall=None) -> list:
        return [name, _pct(f["success_rate"]), _num(f["efficiency_mean"], ".3f"), f"{_num(f['force_mean'])} ± {_num(f['force_std'])}", _pct(best),
                _num(wall and wall / 3600, ".1f")]

    rows = [row("imitation warm start (0 PPO steps)", w["final"])] if w else []
    rows += [row(f"seed {r['seed']} ({r['ppo_steps']} PPO steps)", r["final"], max((c["success_rate"] for c in r["curve"] if c["step"] > 0), default=None),
                 r.get("train_wall_s")) for r in s["runs"]]
    m = s["final"]
    rows.append([f"mean of {len(s['runs'])} seeds (min-max)", f"{_pct(m['success_rate']['mean'])} ({_pct(m['success_rate']['min'])}-{_pct(m['success_rate']['max'])})",
                 _num(m["efficiency_mean"]["mean"], ".3f"), _num(m["force_mean"]["mean"]), "", ""])
    target = (f" Target (mean over seeds >= warm start + 1 s.e. = {_pct(t['needed_success'])}, efficiency not lower): "
              f"{'met' if t['met'] else 'not met'}." if t else "")
    return (f"The {s['pipeline']} pipeline, {s['acts']}, on {s['final_episodes']} held-out episodes from seed {s['eval_seed']} "
            f"(the curve: {s['eval_episodes']} every evaluation).{target}\n\n"
            + _table(["policy", "success", "efficiency", "force while imaging (N)", "best on the curve", "training wall (h)"], rows))


def table_engines(folder: Path) -> str:
    s = _load(folder, "engines.json")
    if s is None:
        return ""
    a = s["agree"]
    rows = [[e, _spread(a["final_success"][e], _pct), _spread(a["last_reward"][e], lambda v: _num(v, ".1f")),
             _num(s[e]["wall_s"], ".0f")] for e in ("sb3", "rllib")]
    return (f"{len(s['sb3']['runs'])} seeds of {s['sb3']['runs'][0]['ppo_steps']} PPO steps per engine, the policy alone on "
            f"{s['sb3']['final_episodes']} held-out episodes from seed {s['sb3']['eval_seed']}. Within the seeds' spread: "
            f"{a['within_spread']} (final success ranges overlap: {a['final_success']['overlap']}; last-bin reward: "
            f"{a['last_reward']['overlap']}).\n\n" + _table(["engine", "final success, mean (min-max)", "training reward, last bin", "wall s"], rows))


def _spread(values: list, fmt) -> str:
    return "—" if not values else f"{fmt(sum(values) / len(values))} ({fmt(min(values))}-{fmt(max(values))})"


def table_us_gallery(folder: Path) -> str:
    return "Images only: `us_gallery.png`.\n" if (folder / "us_gallery.png").exists() else ""


TABLES = {"force-tracking": table_force_tracking, "scripted": table_scripted, "robustness": table_robustness, "pipelines": table_pipelines,
          "f2d-vs-d2f": table_f2d_vs_d2f, "breathing": table_breathing, "spine": table_spine, "us-gallery": table_us_gallery,
          "sr-offset": table_sr_offset, "generalisation": table_generalisation, "ppo-runs": table_ppo_runs, "engines": table_engines}
"""experiment -> the Markdown table of its results folder (empty if it has no results)."""


# ---------------------------------------------------------------------------- docs/results.md


def _short(commit: str) -> str:
    """A commit's short hash, keeping a "+dirty" mark."""
    return commit[:7] + ("+dirty" if commit.endswith("+dirty") else "")


def results_markdown(results: Path) -> str:
    """docs/results.md: per config, the paper's figure beside ours with what produced it, and the list of what was
    tried and not adopted (a link to docs/not_adopted.md, with its count)."""
    lines = ["# Results", "",
             "Generated by `sonobot reproduce --docs` from `results/*/` and the paper's numbers; do not edit by hand. Each",
             "section is one config under `configs/`, regenerated by the command under its title, and says what produced it:",
             "the *policy alone*, the policy *+ assists* (what finishes its command at test time), the *privileged controller*",
             "(reads the true target: an upper bound), an *imitation warm start* (the shipped policies: behaviour cloning +",
             "DAgger of the privileged controller, 0 PPO steps: not reinforcement learning) or *PPO* (trained here by",
             "reinforcement learning). A *quick* result ran on the config's tiny budget (`--quick`): it shows that the command",
             "runs, not what the full budget gives; a *reduced* one ran with the settings named changed from its config.",
             "", f"The session folders and scripts that earlier results came from are in git history up to commit {ARCHIVE_COMMIT},",
             f"and so is the long account of how each figure was reached, whose sections docstrings still cite by name",
             f"(\"Robustness\", \"The phantom's yaw\", ...): `git show {ARCHIVE_COMMIT}:docs/results.md`.", ""]
    lines += ["| config | figure or table | produced by | results |", "|---|---|---|---|"]
    sections, pending = [], []
    for n in names():
        meta, data = read(config_path(n))
        folder = results / n
        manifest = _load(folder, "manifest.json")
        state = "none yet" if manifest is None else _budget(manifest) + f" ({_short(manifest['commit'])})"
        lines.append(f"| `{n}` | {meta.title} | {meta.produced_by} | {state} |")
        if manifest is None:  # one line each, together at the end
            pending.append(f"- `sonobot reproduce {n}` ({meta.experiment}): {meta.title}; produced by: **{meta.produced_by}**."
                           + (f" Paper: {meta.paper}" if meta.paper else "") + _in_progress(results / "runs", n, data))
            continue
        body = [f"## {meta.title}", "", f"- `sonobot reproduce {n}` ({meta.experiment}); produced by: **{meta.produced_by}**."]
        if meta.paper:
            body.append(f"- Paper: {meta.paper}")
        body += [f"- Ours ({_budget(manifest)} budget, commit {_short(manifest['commit'])}, "
                 f"seeds {json.dumps(manifest['seeds'])}, {manifest['wall_s']:.0f} s on {manifest['machine'].get('cpu')}):", ""]
        body += [TABLES.get(meta.experiment, lambda _: "")(folder).rstrip(), ""]
        figures = [f"![{n}](../results/{n}/{p.name})" for p in sorted(folder.glob("*.png"))]
        body += figures + [""] * bool(figures)
        sections += body
    tried = ROOT / "docs" / "not_adopted.md"
    lines += [""] + sections
    if pending:
        lines += ["## Not run yet", ""] + pending + [""]
    if tried.exists():
        n = sum(line.startswith("- ") for line in tried.read_text().splitlines())
        lines += ["## Tried and not adopted", "", f"{n} attempts, one line each, with what they gave: [not_adopted.md](not_adopted.md).", ""]
    return "\n".join(lines).rstrip() + "\n"
