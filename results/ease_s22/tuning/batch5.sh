#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030 9060 9090; do
  ./pairm.sh e05 '{}' phantom3 interference-moved $s
  ./pairm.sh e00 '{"window_s": 0.1}' phantom3 interference-moved $s
done
