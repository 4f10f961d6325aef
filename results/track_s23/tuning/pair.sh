#!/bin/bash
# pair.sh MODE PHANTOM COND SEED0 OUTDIR [SCRIPT] : 30 trials of SCRIPT (default: cell.py here; session 24's
# results/occl_s24/tuning/hold.py takes the same arguments) in two processes of 15; prints both counts.
here="$(dirname "$0")"; m="$1"; p="$2"; c="$3"; s="$4"; d="$5"; script="${6:-$here/cell.py}"; mkdir -p "$d"
tag="$(echo "$m" | tr -dc 'a-z0-9.')"
python "$script" "$m" "$p" "$c" "$s" 15 "$d/${tag}_${p}_${c}_${s}.json" &
python "$script" "$m" "$p" "$c" "$((s + 15))" 15 "$d/${tag}_${p}_${c}_$((s + 15)).json" &
wait
