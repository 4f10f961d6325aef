#!/bin/bash
# Session 23, batch 7: the module with version 2 of the reading (the profiles matched over the columns coupled in both:
# on the dome's slope the edge of contact no longer drives it), at 749932b.
"$(dirname "$0")/module.sh" v2
