#!/bin/bash
# Session 21, fifth version of the search: the scan along the array keeps its size until a
# view reaches the similarity goal (SearchConfig.keep_along; tuning/README.md, seeds
# 9000-9299 only). Fresh seeds 12000-12049 and 13000-13049 first, then the seeds of version 4
# (3000-8000, 10000, 11000) for paired comparisons.
exec "$(dirname "$0")/deciding.sh" v5 "" "12000 13000" "3000 4000" "5000 6000" "7000 8000" "10000 11000"
