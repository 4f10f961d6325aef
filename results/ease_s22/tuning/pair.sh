#!/bin/bash
# pair.sh MODE PHANTOM COND SEED0 : 30 trials in two processes of 15
here=$(cd "$(dirname "$0")" && pwd); cd "$here/../../.."; source .venv/bin/activate; export OPENBLAS_NUM_THREADS=1
m=$1; ph=$2; c=$3; s=$4; d=/tmp/land/out; mkdir -p $d  # scratch; its episodes are gathered in episodes.csv
python $here/cell.py $m $ph $c $s 15 $d/${m}_${ph}_${c}_${s}_a.json 2>/dev/null | grep -v argv &
python $here/cell.py $m $ph $c $((s+15)) 15 $d/${m}_${ph}_${c}_${s}_b.json 2>/dev/null | grep -v argv &
wait
