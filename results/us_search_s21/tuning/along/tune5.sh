#!/bin/bash
cd "$(dirname "$0")/../../../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
A=results/us_search_s21/tuning/along
for v in 'p1 {"peak": 0.75, "xfloor": 1.0}' 'p2 {"peak": 0.75, "xfloor": 0.6}'; do
    n=${v%% *}; j=${v#* }
    python $A/runv5.py 9100 100 "$j" 2>/dev/null | grep -v "^argv\|^pybullet" > $A/${n}_9100.txt &
    python $A/runv5.py 9200 100 "$j" 2>/dev/null | grep -v "^argv\|^pybullet" > $A/${n}_9200.txt &
    wait
done
