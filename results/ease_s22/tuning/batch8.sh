#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030; do for m in ff0.5 none; do
  ./pair.sh $m phantom2 moved $s
done; done
