#!/bin/bash
# Session 14: does the state hold the probe-target offset better with a state encoder that has
# spatial-softmax keypoints (SRModelConfig.keypoints)? The shipped general policy's SR command
# (src/sonobot/pretrained/general/README.md) on its data (data9/, collected by
# results/ours_search20/rebuild_s11.sh) with --keypoints 16; then the offset probe of both SR
# models broken down (offset_breakdown.py), and a CNN trained for the offset alone on the same
# frames at 128 and 64 px (offset_ceiling.py). Re-run to redo what is missing.
# The general policy's warm start on the keypoint model was not run: its state holds the
# offset no better (docs/results.md, "The offset in the camera frame (session 14)").
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
H=results/keypoints_s14
[ -f runs/sr_kp16/sr.pt ] || sonobot train-sr --data data9/sr_phantom1 data9/sr_moving data9/sr_interf data9/sr_random_static data9/sr_spine \
    --out runs/sr_kp16/sr.pt --channels 16 32 32 --epochs 6 --max-minutes 45 --threads 2 --seed 0 --offset-weight 1 --yaw-weight 1 \
    --keypoints 16 --no-progress
cp runs/sr_kp16/sr_report.json results/sr/sr_kp16_report.json
[ -f $H/offset_breakdown.txt ] || python $H/offset_breakdown.py src/sonobot/pretrained/general/sr.pt runs/sr_kp16/sr.pt > $H/offset_breakdown.txt
[ -f $H/offset_ceiling_128.json ] || python $H/offset_ceiling.py --size 128 --minutes 22 --seed 0 --out $H/offset_ceiling_128.json
[ -f $H/offset_ceiling_64.json ] || python $H/offset_ceiling.py --size 64 --minutes 30 --seed 0 --out $H/offset_ceiling_64.json
[ -f $H/state_mlp_probe.txt ] || python $H/state_mlp_probe.py src/sonobot/pretrained/general/sr.pt runs/sr_kp16/sr.pt > $H/state_mlp_probe.txt
[ -f $H/offset_ceiling_64_half.json ] || python $H/offset_ceiling.py --size 64 --minutes 30 --seed 0 --train-fraction 0.5 --out $H/offset_ceiling_64_half.json
