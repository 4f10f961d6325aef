#!/bin/bash
# Session 25: do seeded Table I episodes repeat on another CPU? Session 24 ran Table I on an AVX2 machine; this one has
# AVX-512, where numpy's OpenBLAS and torch's oneDNN choose other kernels. The moving cells of phantoms 2 and 3 on
# seeds 5000 (session 24's best measured configuration, results/motion_s24/centred/seed5000), once with each library's
# own choice for this CPU (SONOBOT_NATIVE_KERNELS=1) and once held to AVX2 (the default since session 25,
# sonobot.utils.kernels); side by side. Then the static cells of phantoms 1 and 3 with the AVX2 kernels (session 23's
# cells of that configuration, cached since). Then: python results/kernels_s25/compare.py > results/kernels_s25/compare.md
set -e
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
cell() {
  local out="$1"; shift
  sonobot experiment robustness --trials 30 --seed 5000 --policy runs/ensemble3_sweep_still --methods ours --ease-press \
      --us-centre "$@" --out-dir "results/kernels_s25/$out" --cache-dir "runs/kernels_s25/$out"
}
SONOBOT_NATIVE_KERNELS=1 cell native --phantoms phantom2 phantom3 --conditions moved interference-moved > /dev/null &
cell pinned --phantoms phantom2 phantom3 --conditions moved interference-moved > /dev/null &
wait
cell pinned_static --phantoms phantom1 phantom3 --conditions static > /dev/null
