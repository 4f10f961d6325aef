#!/bin/bash
cd /tmp/land
source /work/main/.venv/bin/activate
export OPENBLAS_NUM_THREADS=1
E=/work/main/runs/ensemble3_2x_r30
run() { python follow.py $E $1 moving $2 9000 60 "$3" > $4 2>/dev/null; }
run phantom2 none '{"off":1}' b60_p2m.txt & run phantom2 none '{}' f60_p2m.txt & wait
run phantom3 none '{"off":1}' b60_p3m.txt & run phantom3 none '{}' f60_p3m.txt & wait
run phantom2 occlusion '{"off":1}' b60_p2i.txt & run phantom2 occlusion '{}' f60_p2i.txt & wait
run phantom3 occlusion '{"off":1}' b60_p3i.txt & run phantom3 occlusion '{}' f60_p3i.txt & wait
