#!/bin/bash
# Session 26: F2D against D2F on the current code, eight training seeds per arm (0-7), as far as STEPS (default 30000:
# the first three 10k-step bins, where the 3-seed 100k study of sessions 3-7 had the arms closest: -134.2 / -130.4,
# -123.4 / -135.4, -118.9 / -123.9). Same options as that study and session 20's first-bin run otherwise. Re-running
# with a larger STEPS resumes every run from its last checkpoint (the PPO learning rate is constant, so a run's first
# steps do not depend on its budget). Then: python results/f2d_vs_d2f_s26/bins.py > results/f2d_vs_d2f_s26/bins.md
# run.sh STEPS SEEDS OUT (session 29): the first SEEDS seeds per arm only (default 8), the command's outputs into OUT
# (default this folder), e.g. run.sh 100000 5 results/f2d_vs_d2f_s26/seeds5; then bins.py OUT
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment f2d-vs-d2f --steps "${1:-30000}" --seeds "${2:-8}" --episodes 10 --checkpoint-every 5000 \
    --sr src/sonobot/pretrained/sr.pt --root runs/f2d_vs_d2f_s26 --out-dir "${3:-results/f2d_vs_d2f_s26}"
