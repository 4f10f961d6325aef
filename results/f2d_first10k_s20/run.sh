#!/bin/bash
# Session 20: the first 10k PPO steps of F2D and D2F on eight training seeds each (0-7), the
# budget where the 3-seed 100k study (results/f2d_vs_d2f.json) had F2D 3.8 reward points
# behind, inside the seed spread. Same options as that study but --steps 10000 --seeds 8
# --episodes 10; then first_bin.py gives each seed's mean episode reward over steps 0-10k.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
sonobot experiment f2d-vs-d2f --steps 10000 --seeds 8 --episodes 10 --checkpoint-every 5000 \
    --sr src/sonobot/pretrained/sr.pt --root runs/f2d_first10k --out-dir results/f2d_first10k_s20 > runs/f2d_first10k.log 2>&1
python results/f2d_first10k_s20/first_bin.py > results/f2d_first10k_s20/first_bin.md
