#!/bin/bash
# Session 31: pipeline p2 (the CAE latent S^I with the measured force and US state, the paper's Pipeline 2) trained by
# PPO from scratch, no warm start, with the options of the F2D arm of results/f2d_vs_d2f_s26/run.sh (pipeline ours,
# F2D): phantom 1 of stiffness 1-6 N/mm unknown to the agent, the shipped SR model, 10 evaluation episodes from seed
# 1000, checkpoints every 5k. The pipelines command with --pipelines ours and these options repeats that arm's runs
# (the first 5k steps of seed 0, 24 episodes, checked line for line against results/f2d_vs_d2f_s26/runs/f2d__s0),
# so p2's runs compare with the committed ones of ours. run.sh SEEDS (default 4); re-running resumes. Then:
# python results/p2_scratch_s31/bins.py > results/p2_scratch_s31/bins.md
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment pipelines --pipelines p2 --steps 100000 --seeds "${1:-4}" --episodes 10 --checkpoint-every 5000 \
    --sr src/sonobot/pretrained/sr.pt --stiffness-range 1 6 --root runs/p2_scratch_s31 --out-dir results/p2_scratch_s31
