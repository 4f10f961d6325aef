# Sourced by the Table I run scripts (results/surface_s32/run.sh, results/fresh_s33/run.sh): from the repository root,
# with the project's environment and one BLAS thread, and with the shipped ensemble with session 19's gated sweep
# (runs/ensemble3_sweep_still, the policy they run) built if it is not there.
set -e
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source .venv/bin/activate
export OPENBLAS_NUM_THREADS=1
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
