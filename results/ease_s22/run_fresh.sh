#!/bin/bash
# Session 22, after run.sh and run_swept.sh met their rules: a fresh seed set, 10000-10029, never
# run before, for the plain shipped ensemble, the ensemble with the eased press, and the ensemble
# with session 19's gated sweep and the eased press (Table I, ours, 30 trials per cell). A check
# out of sample of the four seed sets the rules were decided on; no rule.
# Then: python results/ease_s22/compare_fresh.py > results/ease_s22/compare_fresh.md
#
# Usage: results/ease_s22/run_fresh.sh WHICH... (plain, eased, swept; two calls side by side)
set -e
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
for which in "$@"; do
  case "$which" in
    plain) opts=(--policy ensemble) ;;
    eased) opts=(--policy ensemble --ease-press) ;;
    swept) opts=(--policy runs/ensemble3_sweep_still --ease-press) ;;
    *) echo "run_fresh.sh: unknown run $which (plain, eased, swept)" >&2; exit 2 ;;
  esac
  sonobot experiment robustness --trials 30 --seed 10000 --methods ours "${opts[@]}" \
    --out-dir "results/ease_s22/fresh/$which/seed10000" --cache-dir runs/robustness_ease
done
