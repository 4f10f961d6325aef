#!/bin/bash
# Session 15: more varied data for the general SR model (docs/results.md, "The offset in the camera
# frame (session 14)": the offset generalizes from ~580 training episodes, and half of them does worse).
# data9's five sets (src/sonobot/pretrained/general/README.md) again with new master seeds (data15/),
# and a fresh test set of a fifth of their size that no model trains on (data15/test_*).
# An unfinished folder is resumed by re-running this script.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
C="sonobot collect --workers 2 --no-progress"
for prefix in "" test_; do
    if [ -z "$prefix" ]; then s=20000; k=1; else s=30000; k=5; fi
    $C --episodes $((300 / k)) --phantom phantom1 --seed $s --out data15/${prefix}sr_phantom1
    $C --episodes $((90 / k)) --phantom random --motion moving --seed $((s + 100)) --out data15/${prefix}sr_moving
    $C --episodes $((90 / k)) --env-id sonobot/UltrasoundScanInterference-v0 --seed $((s + 200)) --out data15/${prefix}sr_interf
    $C --episodes $((120 / k)) --phantom random --seed $((s + 400)) --out data15/${prefix}sr_random_static
    $C --episodes $((40 / k)) --phantom spine --seed $((s + 300)) --out data15/${prefix}sr_spine
done
