#!/bin/bash
# Session 31: the hopper (hop.py) on the three weakest cells' 180 tuning episodes (seeds 9000-9059), as the
# explorations of sessions 28-30: blocks of 30 through results/track_s23/tuning/pair.sh (weak.sh there), then summary.py.
# run.sh [SETTINGS]: Hopper fields as JSON (default: its defaults). Run with '{"gate": 0.55}',
# '{"above": 0.9, "after_s": 1.0, "gate": 0.55}' and '{"above": 0.9, "after_s": 0.5, "gate": 0.5}'; then churn.py.
settings="${1:-{\}}"
bash "$(dirname "$0")/../../track_s23/tuning/weak.sh" "$settings" results/gate_s31/tuning results/gate_s31/tuning/hop.py
