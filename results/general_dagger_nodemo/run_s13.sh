#!/bin/sh
# Session 13: the session-12 fine-tune (results/general_dagger/run_s12.sh) without its
# labeller-only round 0 (--bc-episodes 0): the shipped general policy drives every DAgger
# round from the first. Seed 3 (or the seed given). Then its Table I on seeds 5000-5029.
# Re-run to resume (the warm start resumes by round; Table I cells are cached).
set -e
cd "$(dirname "$0")/../.."
. .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
SEED=${1:-3}
RUN=runs/general_nodemo_seed$SEED
RESUME=""
[ -e "$RUN/config.json" ] && RESUME="--resume"
[ -e "$RUN/checkpoints/latest" ] || sonobot train --pipeline ours --init-from general --run-dir $RUN --steps 0 --envs 6 --seed $SEED \
    --bc-episodes 0 --dagger-rounds 8 --dagger-episodes 40 --bc-learning-rate 3e-4 --log-std-init -1.6 --learning-rate 1e-4 \
    --target-kl 0.015 --phantom any --history 1 --expert-boost proportional --expert-press-force 15 \
    --expert-max-boost 0 --expert-recover-force 4 --expert-yaw-blind unseen --expert-sweep-mm 5 \
    --env-variant motion=static --env-variant motion=static,interference=occlusion \
    --env-variant motion=moving --env-variant motion=moving,interference=occlusion \
    --env-variant phantom=phantom3,motion=static,interference=occlusion \
    --env-variant phantom=phantom3,motion=moving,interference=occlusion $RESUME
OUT=results/general_dagger_nodemo/seed$SEED
mkdir -p $OUT
cp $RUN/bc.json $RUN/config.json $OUT/
sonobot experiment robustness --trials 30 --policy $RUN/checkpoints/step_0 --methods ours \
    --out-dir $OUT --cache-dir runs/robustness
