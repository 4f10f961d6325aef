#!/bin/bash
# Session 24: Table I's moving cells again, on version 2 of the motion model (sonobot.sim.motion.MOTION_VERSION).
# Version 1 moved the phantom back onto its drift boundary within one physics step after a shift by hand that ended
# beyond it: a jump of 9 mm median (up to 32 mm) in 38% of 20-s moving episodes. On the moving dome such a jump drove
# the flank into the probe (a force-limit stop, phantom 3 moved seed 5000 at 8.7 s: the phantom 11 mm in 17 ms).
# Static cells do not move the phantom and keep their cache; moving cells are keyed by the motion version and run again.
#
# Configurations (CONFIG):
#   centred  - session 23's best measured: runs/ensemble3_sweep_still, --ease-press --us-centre
#   eased    - session 22's best by the rules: runs/ensemble3_sweep_still, --ease-press
#   baseline - the depth-camera baseline
#   plain    - the shipped ensemble alone (no sweep, no finisher), what sonobot demo --policy ensemble runs; its moving
#              cells only (its static cells of seeds 5000-8000 are sessions 17 and 19's, results/ensemble3_s17 and
#              results/sweep_s19/plain; a static phantom does not depend on the motion model, and session 22 repeated the
#              dome's four cells of seeds 5000 episode for episode at its HEAD)
#
# Rule, set before the run (session 23's, on the new motion model): the centring joins the best configuration if, over
# the four seed sets 5000-8000, it leads "eased" on the moving cells (960 episodes) by at least two standard errors of
# the difference and is behind it on the whole table on no seed set. Then: python results/motion_s24/compare.py
#
# Usage: results/motion_s24/run.sh CONFIG SEED... (two calls side by side)
set -e
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
config="$1"; shift
case "$config" in
  centred) opts=(--policy runs/ensemble3_sweep_still --methods ours --ease-press --us-centre) ;;
  eased) opts=(--policy runs/ensemble3_sweep_still --methods ours --ease-press) ;;
  baseline) opts=(--methods baseline --conditions moved interference-moved) ;;
  plain) opts=(--policy ensemble --methods ours --conditions moved interference-moved) ;;
  *) echo "unknown CONFIG $config (centred | eased | baseline | plain)" >&2; exit 2 ;;
esac
for seed in "$@"; do
  sonobot experiment robustness --trials 30 --seed "$seed" "${opts[@]}" \
    --out-dir "results/motion_s24/$config/seed$seed" --cache-dir runs/robustness_ease
done
