#!/bin/bash
# Session 19: what a controller that sees the target only through the scene camera can reach in
# Table I's interference-moved cells of phantoms 2 and 3, the cells that no policy has passed
# at 90%. The labeller of the shipped policies (15 N, no image feedback, a light touch off the
# target, blind to the dome's yaw with its 5 mm search: src/sonobot/pretrained/ensemble/README.md)
# on moving phantoms under camera occlusion, seeds 5000-5029 and 6000-6029 (Table I's), as it
# is (it reads the true target throughout) and with --camera-blind (it holds the target where
# it was last seen while the camera is occluded) into results/camera_blind_s19/{sighted,blind}_<seed>/.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
L=(experiment scripted --press-force 15 --max-press-boost 0 --recover-force 4 --boost-mode proportional --yaw-blind unseen
   --sweep-mm 5 --phantoms phantom3 phantom2 --motions moving --interference occlusion --episodes 30)
for seed in 5000 6000; do
    sonobot "${L[@]}" --seed $seed --out-dir results/camera_blind_s19/sighted_$seed > runs/camera_blind_sighted_$seed.log 2>&1 &
    sonobot "${L[@]}" --seed $seed --camera-blind --out-dir results/camera_blind_s19/blind_$seed > runs/camera_blind_blind_$seed.log 2>&1 &
    wait
done
echo "camera_blind_s19 run.sh done $(date)"
