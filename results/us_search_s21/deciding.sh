#!/bin/bash
# deciding.sh NAME SETTINGS PAIR...: the spine experiment of one search version, 50 episodes per
# seed set, into results/us_search_s21/NAME_seedSEED (skipping sets already there), the two
# sets of each PAIR ("SEED SEED") side by side. SETTINGS: --us-search-settings JSON, or "" for
# the defaults. Called by run4.sh and run5.sh.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
mkdir -p runs
name=$1 settings=$2
shift 2
one_set() {
    local out=results/us_search_s21/${name}_seed$1
    [ -f "$out/spine.json" ] && return 0
    sonobot experiment spine --episodes 50 --seed "$1" --us-search ${settings:+--us-search-settings "$settings"} \
        --out-dir "$out" > "runs/us_search_${name}_$1.log" 2>&1
}
for pair in "$@"; do
    for seed in $pair; do one_set "$seed" & done
    wait
done
