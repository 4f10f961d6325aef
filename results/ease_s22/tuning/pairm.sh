#!/bin/bash
# pairm.sh LABEL JSON PHANTOM COND SEED0 : 30 trials in two processes of 15 -> out/LABEL_PHANTOM_COND_SEED_{a,b}.json
here=$(cd "$(dirname "$0")" && pwd); cd "$here/../../.."; source .venv/bin/activate; export OPENBLAS_NUM_THREADS=1
l=$1; j=$2; ph=$3; c=$4; s=$5; d=/tmp/land/out; mkdir -p $d  # scratch; its episodes are gathered in episodes.csv
python $here/cellm.py "$j" $ph $c $s 15 $d/${l}_${ph}_${c}_${s}_a.json 2>/dev/null | grep -v argv &
python $here/cellm.py "$j" $ph $c $((s+15)) 15 $d/${l}_${ph}_${c}_${s}_b.json 2>/dev/null | grep -v argv &
wait
