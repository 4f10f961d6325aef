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
. results/general_dagger/fine_tune_options.sh
[ -e "$RUN/checkpoints/latest" ] || sonobot train $FINE_TUNE_OPTIONS --run-dir $RUN --seed $SEED --bc-episodes 0 \
    $GENERAL_VARIANTS $RESUME
OUT=results/general_dagger_nodemo/seed$SEED
mkdir -p $OUT
cp $RUN/bc.json $RUN/config.json $OUT/
sonobot experiment robustness --trials 30 --policy $RUN/checkpoints/step_0 --methods ours \
    --out-dir $OUT --cache-dir runs/robustness
