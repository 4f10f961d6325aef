# Sourced from the repository root by the session 15-17 scripts on the 2x SR model: the venv,
# one BLAS thread per process, and the commands below.
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1

# general_2x RUN_DIR SEED ROUNDS BC_COPY: the shipped general policy's warm start
# (src/sonobot/pretrained/general/README.md, the same options) on the SR model trained on twice
# the episodes (results/data2x_s15/run.sh: runs/sr_2x), with SEED and ROUNDS DAgger rounds. It
# resumes a stopped warm start at its next round and skips a finished one; then it copies the
# run's bc.json (the warm start's figures) to BC_COPY.
general_2x() {
    local R=$1 RESUME=
    if [ ! -d "$R/checkpoints/step_0" ]; then
        # resume only where a warm start or a checkpoint was saved: a run stopped before its
        # first round (the demonstrations) was saved leaves only config.json and sr.pt, and
        # starts again
        [ -d "$R/warm_start" ] || [ -d "$R/checkpoints" ] && RESUME=--resume
        sonobot train --pipeline ours --sr runs/sr_2x/sr.pt --run-dir "$R" --steps 0 --envs 6 --seed "$2" \
            --bc-episodes 80 --dagger-rounds "$3" --dagger-episodes 40 --log-std-init -1.6 --learning-rate 1e-4 \
            --target-kl 0.015 --phantom any --history 1 --expert-boost proportional --expert-press-force 15 \
            --expert-max-boost 0 --expert-recover-force 4 --expert-yaw-blind unseen --expert-sweep-mm 5 \
            --env-variant motion=static --env-variant motion=static,interference=occlusion \
            --env-variant motion=moving --env-variant motion=moving,interference=occlusion \
            --env-variant phantom=phantom3,motion=static,interference=occlusion \
            --env-variant phantom=phantom3,motion=moving,interference=occlusion $RESUME
    fi
    mkdir -p "$(dirname "$4")"
    cp "$R/bc.json" "$4"
}

# from_warm_start FROM R ROUNDS WS: the run folder R (left alone if it exists) that goes on from WS, a copy of run
# FROM's warm start: FROM's config.json with ROUNDS DAgger rounds and R as its folder, FROM's SR model, WS as its
# warm start. Rounds 0-K of a warm start do not depend on its number of rounds (round k's episodes are seeded by seed
# + 10000 k, its fit by seed + k), so general_2x R then resumes FROM's warm start with another number of rounds.
from_warm_start() {
    [ -d "$2" ] && return 0
    mkdir -p "$2"
    python - "$1" "$2" "$3" <<'PY'
import json, sys
src, run, rounds = sys.argv[1:]
c = json.load(open(f"{src}/config.json"))
c["bc"]["dagger_rounds"], c["run_dir"] = int(rounds), run
json.dump(c, open(f"{run}/config.json", "w"), indent=2)
PY
    cp "$1/sr.pt" "$2/sr.pt"
    cp -a "$4" "$2/warm_start"
}

# table1 POLICY OUT TAG: Table I (ours, 30 trials per cell) of POLICY on seeds 5000-5029 and
# 6000-6029 (or the first seeds of the sets in $SEEDS) into OUT/seed<seed>/, each seed set in two
# halves run side by side (runs/t1_TAG_<seed>_{a,b}/ and their logs), then put together from the
# cache. A seed set whose robustness.json exists is skipped.
table1() {
    local T=(experiment robustness --trials 30 --cache-dir runs/robustness --policy "$1" --methods ours) seed
    for seed in ${SEEDS:-5000 6000}; do
        [ -f "$2/seed$seed/robustness.json" ] && continue
        sonobot "${T[@]}" --seed $seed --phantoms phantom1 phantom2 --out-dir runs/t1_$3_${seed}_a > runs/t1_$3_${seed}_a.log 2>&1 &
        sonobot "${T[@]}" --seed $seed --phantoms phantom3 spine --out-dir runs/t1_$3_${seed}_b > runs/t1_$3_${seed}_b.log 2>&1 &
        wait
        sonobot "${T[@]}" --seed $seed --out-dir "$2/seed$seed"  # every cell now comes from the cache
    done
}

# ensemble_2x OUT RUN_DIR...: the ensemble of the finished warm starts RUN_DIR... (sonobot
# ensemble: the mean of their actions) into OUT, unless OUT holds one already.
ensemble_2x() {
    local E=$1 m
    shift
    for m in "$@"; do
        [ -d "$m/checkpoints/step_0" ] || { echo "no $m/checkpoints/step_0: run the script that makes it first" >&2; return 1; }
    done
    [ -e "$E/ensemble.json" ] || sonobot ensemble "${@/%//checkpoints/step_0}" --out "$E"
}
