#!/bin/bash
# Session 14: a state encoder with spatial-softmax keypoints (SRModelConfig.keypoints), on the
# data of the shipped general policy (data9/, collected by results/ours_search20/rebuild_s11.sh),
# then the general policy's warm start (its documented command) on it. Re-run to resume: the SR
# model is kept once written and the warm start resumes at the round after the last one saved.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
DATA=(data9/sr_phantom1 data9/sr_moving data9/sr_interf data9/sr_random_static data9/sr_spine)
[ -f runs/sr_kp16/sr.pt ] || sonobot train-sr --data "${DATA[@]}" --out runs/sr_kp16/sr.pt --channels 16 32 32 --epochs 6 \
    --max-minutes 45 --threads 2 --seed 0 --offset-weight 1 --yaw-weight 1 --keypoints 16 --no-progress
echo "sr done $(date)"
# the offset and yaw probes of the shipped general policy's SR model and of the keypoint one, same held-out episodes
[ -f results/keypoints_s14/sr_offset.json ] || sonobot experiment sr-offset --sr src/sonobot/pretrained/general/sr.pt runs/sr_kp16/sr.pt \
    --data "${DATA[@]}" --out results/keypoints_s14/sr_offset.json
[ "${1:-}" = sr ] && exit 0
R=(); [ -d runs/ours_kp16/warm_start ] && R=(--resume)
[ -d runs/ours_kp16/checkpoints/step_0 ] || sonobot train --pipeline ours --sr runs/sr_kp16/sr.pt --run-dir runs/ours_kp16 --steps 0 --envs 6 --seed 0 \
    --bc-episodes 80 --dagger-rounds 20 --dagger-episodes 40 --log-std-init -1.6 --learning-rate 1e-4 \
    --target-kl 0.015 --phantom any --history 1 --expert-boost proportional --expert-press-force 15 \
    --expert-max-boost 0 --expert-recover-force 4 --expert-yaw-blind unseen --expert-sweep-mm 5 \
    --env-variant motion=static --env-variant motion=static,interference=occlusion \
    --env-variant motion=moving --env-variant motion=moving,interference=occlusion \
    --env-variant phantom=phantom3,motion=static,interference=occlusion \
    --env-variant phantom=phantom3,motion=moving,interference=occlusion "${R[@]}"
echo "policy done $(date)"
