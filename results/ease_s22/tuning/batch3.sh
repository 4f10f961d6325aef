#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030; do for ph in phantom2 phantom3; do for m in stuck; do
  ./pair.sh $m $ph interference-moved $s
done; done; done
for s in 9000; do for m in none stuck ease; do ./pair.sh $m phantom3 moved $s; done; done
