#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030; do ./pair.sh ff0.5 phantom2 interference-moved $s; done
for s in 9000 9030; do ./pair.sh ff0.8 phantom2 moved $s; done
