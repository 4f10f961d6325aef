#!/bin/bash
# assemble.sh [ROUNDS]: after r20.sh (ROUNDS 20, the default; session 27) or run.sh (ROUNDS 30; session 28), the
# policy folders that results/motion2_s27/tuning/batch.sh compares, each with the shipped configuration's gated sweep
# (runs/ensemble3_sweep_still's sweep.json: 3 N every 8 s while the probe moves < 5 mm/s over 2 s):
#   runs/m2_swap    the shipped ensemble with member_0 (seed 0, trained on motion v1) replaced by the seed-0
#                   member trained on motion v2 with ROUNDS DAgger rounds (runs/general_2x_v2_rROUNDS);
#   runs/m2_new     that new member alone;
#   runs/m2_old0    the shipped member_0 alone.
# With ROUNDS other than 20 the first two are runs/m2_swap_rROUNDS and runs/m2_new_rROUNDS.
set -e
cd "$(dirname "$0")/../.."  # the repository root
source .venv/bin/activate
ROUNDS=${1:-20}; S=$([ "$ROUNDS" = 20 ] || echo _r$ROUNDS)
NEW=runs/general_2x_v2_r$ROUNDS/checkpoints/step_0 E=src/sonobot/pretrained/ensemble SW=(--sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2)
# with_sweep DIR CHECKPOINT [SR]: DIR, a copy of CHECKPOINT (with the SR model SR beside it, if given) and the sweep
with_sweep() {
  [ -d $1 ] && return 0
  cp -r $2 $1; [ -z "$3" ] || cp $3 $1/; cp runs/ensemble3_sweep_still/sweep.json $1/
}
with_sweep runs/m2_old0 $E/member_0 $E/sr.pt
[ -d $NEW ] || { echo "no $NEW yet (results/motion2_s27/r20.sh or run.sh makes it): made runs/m2_old0 only" >&2; exit 0; }
with_sweep runs/m2_new$S $NEW
for k in 1 2; do  # the other shipped members as checkpoint folders (a member's SR model is the one beside it)
  [ -d runs/m2_member$k ] || { cp -r $E/member_$k runs/m2_member$k; cp $E/sr.pt runs/m2_member$k/; }
done
[ -d runs/m2_swap$S ] || sonobot ensemble $NEW runs/m2_member1 runs/m2_member2 --out runs/m2_swap$S "${SW[@]}"
