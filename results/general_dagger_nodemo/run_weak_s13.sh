#!/bin/bash
# Session 13: a fine-tune without demonstrations (as run_s13.sh) whose envs weight Table I's
# weakest cells: phantom 2 moving (with and without occlusions) and the occluded moving dome,
# beside static, occluded static and occluded moving episodes on any phantom. Seed 4. Then
# Table I of the mean of it and the general policy on seeds 5000-5029 and 6000-6029 (in
# parallel). Re-run to resume (the warm start resumes by round; cells are cached).
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
SEED=4
RUN=runs/general_weak_seed$SEED
RESUME=""
[ -e "$RUN/config.json" ] && RESUME="--resume"
. results/general_dagger/fine_tune_options.sh
[ -e "$RUN/checkpoints/latest" ] || sonobot train $FINE_TUNE_OPTIONS --run-dir $RUN --seed $SEED --bc-episodes 0 \
    --env-variant phantom=phantom2,motion=moving --env-variant phantom=phantom2,motion=moving,interference=occlusion \
    --env-variant phantom=phantom3,motion=moving,interference=occlusion --env-variant motion=static \
    --env-variant motion=static,interference=occlusion --env-variant motion=moving,interference=occlusion $RESUME
OUT=results/general_dagger_nodemo/weak_seed4
mkdir -p $OUT
cp $RUN/bc.json $RUN/config.json $OUT/
[ -e runs/ensemble_weak2/ensemble.json ] || sonobot ensemble general $RUN/checkpoints/step_0 --out runs/ensemble_weak2
T=(experiment robustness --trials 30 --methods ours --cache-dir runs/robustness --policy runs/ensemble_weak2)
sonobot "${T[@]}" --seed 5000 --out-dir results/ensemble_s13/weak2_seed5000 > runs/s13_weak2_5000.log 2>&1 &
sonobot "${T[@]}" --seed 6000 --out-dir results/ensemble_s13/weak2_seed6000 > runs/s13_weak2_6000.log 2>&1 &
wait
echo "weak2 done $(date)"
