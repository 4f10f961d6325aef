"""Session 13 probe: the shipped ensemble with its SR state averaged over four sub-pixel phases of the
128-px camera image (np.roll by 0 or 1 px in x and y), on Table I cells (seeds 5000-5029).
Usage: python results/ensemble_s13/tta_probe.py POLICY {tta|plain} CELL ... (CELL = phantom/condition)"""
import sys, json, numpy as np
import sonobot.representation.wrapper as W
from sonobot.agents.policy import policy_or_shipped
from sonobot.experiments.robustness import CONDITIONS, run_cell
shifts = [(0, 0), (1, 0), (0, 1), (1, 1)] if sys.argv[2] == "tta" else [(0, 0)]
def observation(self, observation):
    imgs = np.stack([np.roll(observation, s, axis=(0, 1)) for s in shifts])
    return W.encode_images(self.encoder, imgs).mean(axis=0)
W.SRStateWrapper.observation = observation
pol = policy_or_shipped(sys.argv[1])
out = {}
for cell in sys.argv[3:]:
    ph, cond = cell.split("/")
    s, _ = run_cell("ours", ph, dict(CONDITIONS[cond]), 30, 5000, pol)
    out[cell] = s["success_rate"]; print(cell, s["success_rate"], s["miss_offset_mm"], flush=True)
