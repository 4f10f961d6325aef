"""Command line: ``sonobot demo | bench | experiment | reproduce | collect | train-sr | train | evaluate | ensemble``.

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
    "train": ("sonobot.agents.train", "Train a PPO agent for one pipeline."),
    "evaluate": ("sonobot.agents.evaluate", "Evaluate a policy over seeded episodes."),
    "ensemble": ("sonobot.agents.ensemble", "Combine trained policies into one that acts with their mean action."),
    "reproduce": ("sonobot.reproduce", "Regenerate a reported figure or table from configs/NAME.toml into results/NAME/."),
}

# `sonobot bench NAME` -> module; `sonobot experiment NAME` -> module
BENCHES: dict[str, str] = {
    "sim": "sonobot.sim.bench",
    "ultrasound": "sonobot.ultrasound.bench",
    "env": "sonobot.env.bench",
    "sr": "sonobot.representation.bench",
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
}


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
    try:
        return int(mod.run(args) or 0)
    except ValueError as exc:  # bad input: a clear message, no traceback
        print(f"sonobot {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
