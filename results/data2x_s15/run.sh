#!/bin/bash
# Session 15: the general SR model's command (src/sonobot/pretrained/general/README.md) on data9 +
# data15 (collect.sh: the same five sets again with new seeds, twice the episodes), then the offset
# read from its state and from the shipped one's on the fresh test episodes (fresh_probe.py).
# Re-run to redo what is missing.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
H=results/data2x_s15
S="sr_phantom1 sr_moving sr_interf sr_random_static sr_spine"
[ -f runs/sr_2x/sr.pt ] || sonobot train-sr --data $(for s in $S; do echo data9/$s data15/$s; done) \
    --out runs/sr_2x/sr.pt --channels 16 32 32 --epochs 6 --max-minutes 60 --threads 2 --seed 0 --offset-weight 1 --yaw-weight 1 \
    --no-progress
cp runs/sr_2x/sr_report.json results/sr/sr_2x_report.json
[ -f $H/fresh_probe.txt ] || python $H/fresh_probe.py src/sonobot/pretrained/general/sr.pt runs/sr_2x/sr.pt > $H/fresh_probe.txt
