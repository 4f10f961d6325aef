"""Command line: ``sonobot demo | bench | experiment | reproduce | collect | train-sr | train | evaluate | ensemble | export | report | real``.

Each subcommand lives in its own module and is imported only when used, so that
``sonobot --help`` is fast. A module registered here provides ``add_arguments(parser)``
and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# command -> module providing add_arguments(parser) and run(args)
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("sonobot.demo", "Run the shipped policy (or the scripted scan) and write a video and force plot."),
    "collect": ("sonobot.representation.collect", "Collect rollouts for the state-representation model."),
    "train-sr": ("sonobot.representation.train", "Train the state-representation model (CAE + reward predictor)."),
    "train-us": ("sonobot.representation.us", "Train the US image encoder of the us pipeline (an autoencoder on collected US images)."),
    "train": ("sonobot.agents.train", "Train a PPO agent for one pipeline."),
    "evaluate": ("sonobot.agents.evaluate", "Evaluate a policy over seeded episodes."),
    "ensemble": ("sonobot.agents.ensemble", "Combine trained policies into one that acts with their mean action."),
    "export": ("sonobot.agents.export", "Write a training checkpoint as a policy folder to ship (the policy without its optimizer state)."),
    "real": ("sonobot.real.cli", "The real system: run a policy on a UR (or its stand-in), check the path, replay a recording."),
    "report": ("sonobot.report", "Write one static HTML page of a run folder (evaluate --out, demo, experiment, training run)."),
    "reproduce": ("sonobot.reproduce", "Regenerate a reported figure or table from configs/NAME.toml into results/NAME/."),
}

# `sonobot bench NAME` -> module; `sonobot experiment NAME` -> module
BENCHES: dict[str, str] = {
    "sim": "sonobot.bench.sim",
    "ultrasound": "sonobot.bench.ultrasound",
    "env": "sonobot.bench.env",
    "sr": "sonobot.bench.sr",
    "safety": "sonobot.bench.safety",
    "resume": "sonobot.bench.resume",
    "train": "sonobot.bench.train",
    "ray": "sonobot.bench.ray",
    "rllib": "sonobot.bench.rllib",
}
EXPERIMENTS: dict[str, str] = {
    "force-tracking": "sonobot.experiments.force_tracking",
    "us-gallery": "sonobot.experiments.us_gallery",
    "scripted": "sonobot.experiments.scripted",
    "pipelines": "sonobot.experiments.pipelines",
    "f2d-vs-d2f": "sonobot.experiments.f2d_vs_d2f",
    "robustness": "sonobot.experiments.robustness",
    "breathing": "sonobot.experiments.breathing",
    "spine": "sonobot.experiments.spine",
    "sr-offset": "sonobot.experiments.sr_offset",
    "generalisation": "sonobot.experiments.generalisation",
    "ppo-runs": "sonobot.experiments.ppo_runs",
    "engines": "sonobot.experiments.engines",
}


OUTPUT_FILES = ("json",)
"""Options (argparse dests) that name a file a command writes, in every command."""
OUTPUT_FOLDERS = ("out_dir", "root", "run_dir", "work_dir")
"""Options that name a folder a command writes into, in every command."""
OUT_IS_FILE: dict[str, bool] = {"sonobot.demo": False, "sonobot.representation.collect": False, "sonobot.agents.ensemble": False, "sonobot.agents.export": False,
                                "sonobot.representation.train": True, "sonobot.representation.us": True, "sonobot.experiments.us_gallery": True,
                                "sonobot.experiments.sr_offset": True}
"""Whether ``--out`` names a file (True) or a folder (False), by the command's module."""


def check_outputs(args) -> None:
    """ValueError naming the option unless every path the command will write can be written
    (sonobot.utils.timing.check_writable / check_writable_folder): checked before any work."""
    from sonobot.utils.timing import check_writable, check_writable_folder

    for dest in OUTPUT_FILES:
        check_writable(getattr(args, dest, None), "--" + dest.replace("_", "-"))
    for dest in OUTPUT_FOLDERS:
        check_writable_folder(getattr(args, dest, None), "--" + dest.replace("_", "-"))
    out = getattr(args, "out", None)
    if out is not None and args._module in OUT_IS_FILE:
        (check_writable if OUT_IS_FILE[args._module] else check_writable_folder)(out, "--out")


def _lazy_group(sub, name: str, help_: str, table: dict[str, str]) -> None:
    group = sub.add_parser(name, help=help_)
    group_sub = group.add_subparsers(dest="target", required=True, metavar="NAME")
    for key, module in table.items():
        p = group_sub.add_parser(key, help=f"{name} {key}")
        p.set_defaults(_module=module)
        _attach(p, module)


def _attach(parser: argparse.ArgumentParser, module: str) -> None:
    """Add a module's arguments if it can be imported (missing modules fail at run time)."""
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name and module.startswith(exc.name):
            parser.set_defaults(_missing=module)
            return
        raise
    mod.add_arguments(parser)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; only the subcommand named in `argv` imports its module."""
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="sonobot", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    wanted = next((a for a in argv if not a.startswith("-")), None)
    for name, (module, help_) in COMMANDS.items():
        p = sub.add_parser(name, help=help_)
        p.set_defaults(_module=module)
        if name == wanted:
            _attach(p, module)
    for name, table, help_ in (("bench", BENCHES, "Benchmarks (write JSON)."), ("experiment", EXPERIMENTS, "Paper experiments (write results/).")):
        if name == wanted:
            _lazy_group(sub, name, help_, table)
        else:
            sub.add_parser(name, help=help_)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    missing = getattr(args, "_missing", None)
    if missing:
        parser.error(f"'{args.command}' is not available in this version ({missing} is not built yet)")
    mod = importlib.import_module(args._module)
    args._argv = list(argv)  # the words given, for a command that must tell a given option from a default
    try:
        check_outputs(args)
        return int(mod.run(args) or 0)
    except ValueError as exc:  # bad input: a clear message, no traceback
        print(f"sonobot {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file that cannot be read or written: the same, with what the system said
        where = f" ({exc.filename})" if getattr(exc, "filename", None) and str(exc.filename) not in str(exc) else ""
        print(f"sonobot {args.command}: error: {exc}{where}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
