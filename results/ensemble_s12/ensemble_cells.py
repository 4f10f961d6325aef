"""Session 12 probe: does averaging the actions of two DAgger policies (the shipped general
policy and its 8-round fine-tune, runs/general_dagger) raise Table I's weak cells?
Usage: python results/ensemble_s12/ensemble_cells.py OUT.json [--seed S] [CELL ...]  (CELL = phantom/condition;
default: the six cells below 90% with the general policy, seed 5000 as Table I)"""

import argparse
import json
from dataclasses import asdict

import numpy as np

from sonobot.agents.policy import TrainedPolicy, load_shipped_policy
from sonobot.experiments.robustness import CONDITIONS, run_cell


class Mean:
    """Acts with the mean action of its members; builds its envs with the first member's options."""

    def __init__(self, members):
        self.members = members
        self.path = "+".join(str(m.path) for m in members)

    def make_env(self, **overrides):
        return self.members[0].make_env(**overrides)

    def act(self, obs, info=None):
        return np.mean([m.act(obs, info) for m in self.members], axis=0)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--seed", type=int, default=5000)
    parser.add_argument("cells", nargs="*", default=["phantom2/moved", "phantom2/interference-moved", "phantom3/static",
                                                     "phantom3/interference-static", "phantom3/moved", "phantom3/interference-moved"])
    args = parser.parse_intermixed_args()
    out, cells = args.out, args.cells
    policy = Mean([load_shipped_policy("general"), TrainedPolicy("runs/general_dagger/checkpoints/step_0")])
    results = {}
    for cell in cells:
        phantom, cond = cell.split("/")
        options = dict(CONDITIONS[cond])
        summary, episodes = run_cell("ours", phantom, options, 30, args.seed, policy)
        results[cell] = summary["success_rate"]
        print(cell, summary["success_rate"], flush=True)
    json.dump({"cells": results, "trials": 30, "seed": args.seed, "policy": policy.path}, open(out, "w"), indent=2)
