#!/bin/sh
# Session 12: eight more DAgger rounds from the shipped general policy (--init-from general),
# the general run's options otherwise, seed 1 (or the seed given: run_s12.sh 2 trains
# runs/general_dagger_seed2, a third ensemble member, and skips the table: session 12), a lower fit
# learning rate; then its Table I. Re-run to resume (the warm start resumes by round;
# Table I cells are cached).
set -e
cd "$(dirname "$0")/../.."
. .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
SEED=${1:-1}
RUN=runs/general_dagger
[ "$SEED" = 1 ] || RUN=runs/general_dagger_seed$SEED
RESUME=""
[ -e "$RUN/config.json" ] && RESUME="--resume"
[ -e "$RUN/checkpoints/latest" ] || sonobot train --pipeline ours --init-from general --run-dir $RUN --steps 0 --envs 6 --seed $SEED \
    --bc-episodes 80 --dagger-rounds 8 --dagger-episodes 40 --bc-learning-rate 3e-4 --log-std-init -1.6 --learning-rate 1e-4 \
    --target-kl 0.015 --phantom any --history 1 --expert-boost proportional --expert-press-force 15 \
    --expert-max-boost 0 --expert-recover-force 4 --expert-yaw-blind unseen --expert-sweep-mm 5 \
    --env-variant motion=static --env-variant motion=static,interference=occlusion \
    --env-variant motion=moving --env-variant motion=moving,interference=occlusion \
    --env-variant phantom=phantom3,motion=static,interference=occlusion \
    --env-variant phantom=phantom3,motion=moving,interference=occlusion $RESUME
[ "$SEED" = 1 ] || exit 0
sonobot experiment robustness --trials 30 --policy $RUN/checkpoints/step_0 --methods ours \
    --out-dir results/general_dagger --cache-dir runs/robustness
