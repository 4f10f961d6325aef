#!/bin/bash
# Session 21, fourth version of the search: the grown scan across the array turns slower by its
# growth (SearchConfig.grow_slower; tuning/README.md, seeds 9000-9099 only). Fresh seeds
# 10000-10049 and 11000-11049 first, then the seeds of version 3 (3000-8000) for paired comparisons.
# It ran with the defaults of then; keep_along (version 5) is off here, as it was then.
exec "$(dirname "$0")/deciding.sh" v4 '{"keep_along": 0}' "10000 11000" "3000 4000" "5000 6000" "7000 8000"
