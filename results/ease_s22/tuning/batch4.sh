#!/bin/bash
cd "$(dirname "$0")"
for s in 9060 9090; do for ph in phantom3 phantom2; do for m in none stuck; do
  ./pair.sh $m $ph interference-moved $s
done; done; done
for m in none stuck; do ./pair.sh $m phantom3 static 9000; done
