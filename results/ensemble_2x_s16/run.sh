#!/bin/bash
# Session 16: a second, independent warm start on the SR model trained on twice the episodes
# (results/data2x_s15/policy.sh's command with --seed 1: runs/general_2x_s1), and the ensemble of
# the two (sonobot ensemble: the mean of their actions, both reading runs/sr_2x), then Table I
# (ours, 30 trials per cell) of the ensemble on seeds 5000-5029 and 6000-6029, each seed set in two
# halves run side by side. Re-run to go on: a stopped warm start resumes at its next round.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
H=results/ensemble_2x_s16
R=runs/general_2x_s1
if [ ! -d $R/checkpoints/step_0 ]; then
    [ -d $R ] && RESUME=--resume || RESUME=
    sonobot train --pipeline ours --sr runs/sr_2x/sr.pt --run-dir $R --steps 0 --envs 6 --seed 1 \
        --bc-episodes 80 --dagger-rounds 20 --dagger-episodes 40 --log-std-init -1.6 --learning-rate 1e-4 \
        --target-kl 0.015 --phantom any --history 1 --expert-boost proportional --expert-press-force 15 \
        --expert-max-boost 0 --expert-recover-force 4 --expert-yaw-blind unseen --expert-sweep-mm 5 \
        --env-variant motion=static --env-variant motion=static,interference=occlusion \
        --env-variant motion=moving --env-variant motion=moving,interference=occlusion \
        --env-variant phantom=phantom3,motion=static,interference=occlusion \
        --env-variant phantom=phantom3,motion=moving,interference=occlusion $RESUME
fi
cp $R/bc.json $H/bc_seed1.json
E=runs/ensemble_2x
[ -e $E/ensemble.json ] || sonobot ensemble runs/general_2x/checkpoints/step_0 $R/checkpoints/step_0 --out $E
T=(experiment robustness --trials 30 --cache-dir runs/robustness --policy $E --methods ours)
for seed in ${SEEDS:-5000 6000}; do
    [ -f $H/seed$seed/robustness.json ] && continue
    sonobot "${T[@]}" --seed $seed --phantoms phantom1 phantom2 --out-dir runs/t1_e2x_${seed}_a > runs/t1_e2x_${seed}_a.log 2>&1 &
    sonobot "${T[@]}" --seed $seed --phantoms phantom3 spine --out-dir runs/t1_e2x_${seed}_b > runs/t1_e2x_${seed}_b.log 2>&1 &
    wait
    sonobot "${T[@]}" --seed $seed --out-dir $H/seed$seed  # every cell now comes from the cache
done
echo "ensemble_2x run.sh done $(date)"
