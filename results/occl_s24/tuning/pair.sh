#!/bin/bash
# pair.sh MODE PHANTOM COND SEED0 OUTDIR : 30 trials of hold.py in two processes of 15; prints both counts.
here="$(dirname "$0")"; m="$1"; p="$2"; c="$3"; s="$4"; d="$5"; mkdir -p "$d"
tag="$(echo "$m" | tr -dc 'a-z0-9.')"
python "$here/hold.py" "$m" "$p" "$c" "$s" 15 "$d/${tag}_${p}_${c}_${s}.json" &
python "$here/hold.py" "$m" "$p" "$c" "$((s + 15))" 15 "$d/${tag}_${p}_${c}_$((s + 15)).json" &
wait
