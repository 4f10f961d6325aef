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
. results/general_dagger/fine_tune_options.sh
[ -e "$RUN/checkpoints/latest" ] || sonobot train $FINE_TUNE_OPTIONS --run-dir $RUN --seed $SEED --bc-episodes 80 \
    $GENERAL_VARIANTS $RESUME
[ "$SEED" = 1 ] || exit 0
sonobot experiment robustness --trials 30 --policy $RUN/checkpoints/step_0 --methods ours \
    --out-dir results/general_dagger --cache-dir runs/robustness
