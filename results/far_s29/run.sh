#!/bin/bash
# Session 29: far.py on every miss of the base configuration in the three weakest cells (tuning seeds 9000-9059,
# results/motion2_s27/tuning/summary.txt, policyrunsensemble3sweepstill), and on the first ten imaged episodes of each
# for comparison, into results/far_s29/far.txt
cd "$(dirname "$0")/../.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
F=results/far_s29/far.py
{
python $F phantom2 moved 9003 9012 9023 9024 9043 9047
python $F phantom2 moved 9000 9001 9002 9004 9005 9006 9007 9008 9009 9010
python $F phantom2 interference-moved 9004 9021 9030 9045 9047 9048 9050 9053
python $F phantom2 interference-moved 9000 9001 9002 9003 9005 9006 9007 9008 9009 9010
python $F phantom3 interference-moved 9008 9021 9028 9047 9048 9051 9052 9057 9058
python $F phantom3 interference-moved 9000 9001 9002 9003 9004 9005 9006 9007 9009 9010
} 2>&1 | grep -v "argv\|pybullet build" > results/far_s29/far.txt
