#!/bin/bash
# Session 11: rebuild data9 -> runs/sr_yaw -> runs/ours_search20 with their documented commands and seeds.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
c() { [ -f "$1/.done" ] || { sonobot collect "${@:2}" --out "$1" --workers 2 && touch "$1/.done"; }; }
c data9/sr_phantom1 --episodes 300 --phantom phantom1 --seed 0
c data9/sr_moving --episodes 90 --phantom random --motion moving --seed 100
c data9/sr_interf --episodes 90 --env-id sonobot/UltrasoundScanInterference-v0 --seed 200
c data9/sr_random_static --episodes 120 --phantom random --seed 400
c data9/sr_spine --episodes 40 --phantom spine --seed 300
echo "collect done $(date)"
[ -f runs/sr_yaw/sr.pt ] || sonobot train-sr --data data9/sr_phantom1 data9/sr_moving data9/sr_interf data9/sr_random_static data9/sr_spine --out runs/sr_yaw/sr.pt --channels 16 32 32 --epochs 6 --max-minutes 60 --threads 2 --seed 0 --offset-weight 1 --yaw-weight 1
echo "sr done $(date)"
[ -d runs/ours_search20/checkpoints/step_0 ] || python results/ours_search20/train_from_config.py results/ours_search20/config.json
echo "policy done $(date)"
