#!/bin/bash
# Session 23, batch 6: the module with version 1 of the reading (the profiles matched over every column, a best shift
# at the range's edge refused), at fb23910. The base of these seeds is batches 1-5's mode none.
"$(dirname "$0")/module.sh" v1
