#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030; do for ph in phantom2 phantom3; do for m in damp ease; do
  ./pair.sh $m $ph interference-moved $s
done; done; done
