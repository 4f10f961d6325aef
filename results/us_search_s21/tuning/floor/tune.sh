#!/bin/bash
cd "$(dirname "$0")/../../../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
T=results/us_search_s21/tuning
for v in 'v4 {}' 'fl60 {"similarity_floor": 0.6}' 'fl55 {"similarity_floor": 0.55}'; do
    n=${v%% *}; j=${v#* }
    python $T/runmod.py 9100 100 "{\"cfg\": $j}" 2>/dev/null | grep -v "^argv\|^pybullet" > $T/floor/${n}_9100.txt &
    python $T/runmod.py 9200 100 "{\"cfg\": $j}" 2>/dev/null | grep -v "^argv\|^pybullet" > $T/floor/${n}_9200.txt &
    wait
done
