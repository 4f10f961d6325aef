#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030; do for ph in phantom2 phantom3; do for m in none comply hold; do
  [ -f /tmp/land/out/${m}_${ph}_interference-moved_${s}_a.json ] && [ $m != none -o $s != 9000 -o $ph != phantom2 ] && continue
  ./pair.sh $m $ph interference-moved $s
done; done; done
