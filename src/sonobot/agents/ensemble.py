"""``sonobot ensemble``: one policy folder that acts with the mean action of several trained
checkpoints (or shipped policies) of one pipeline and SR model; every ``--policy`` takes it."""

from __future__ import annotations

from sonobot.agents.policy import write_ensemble


def add_arguments(parser) -> None:
    parser.add_argument("members", nargs="+", metavar="MEMBER", help="checkpoint folders or shipped policy names (two or more)")
    parser.add_argument("--out", required=True, help="the ensemble folder to write (must not exist)")


def run(args) -> int:
    out = write_ensemble(args.out, args.members)
    print(f"wrote the ensemble of {len(args.members)} policies to {out}")
    return 0
