#!/bin/bash
cd "$(dirname "$0")"
for s in 9000 9030 9060 9090; do
  ./pairm.sh e05 '{}' phantom2 interference-moved $s
  ./pairm.sh e03 '{"factor": 0.3}' phantom3 interference-moved $s
done
