"""``sonobot ensemble``: one policy folder that acts with the mean action of several trained
checkpoints (or shipped policies) of one pipeline and SR model; every ``--policy`` takes it.
An ensemble given as a member adds its members: ``sonobot ensemble ENS NEW --out DIR``
extends the ensemble ENS by NEW. The folder holds the policy only: a sweep or any other
assist is given where the policy acts (``sonobot evaluate --sweep``, :mod:`sonobot.env.assists`)."""

from __future__ import annotations

import json

from sonobot.agents.policy import ENSEMBLE_FILE, write_ensemble


def add_arguments(parser) -> None:
    parser.add_argument("members", nargs="+", metavar="MEMBER",
                        help="checkpoint folders or shipped policy names (two or more); an ensemble adds its members")
    parser.add_argument("--out", required=True, help="the ensemble folder to write (must not exist)")


def run(args) -> int:
    out = write_ensemble(args.out, args.members)
    members = json.loads((out / ENSEMBLE_FILE).read_text())["members"]  # what it wrote, without loading the models again
    print(f"wrote the ensemble of {len(members)} policies to {out}")
    return 0
