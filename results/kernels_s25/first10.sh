#!/bin/bash
# Which library's kernels part this CPU's episodes from session 24's: the first 10 episodes of phantom 2
# interference-moved, seeds 5000 (centred, as run.sh), under each setting of the kernel variables, with sonobot's own
# setting switched off (SONOBOT_NATIVE_KERNELS=1) so that only the listed variables act. Writes first10.txt.
cd "$(dirname "$0")/../.."
[ -e runs/ensemble3_sweep_still/ensemble.json ] || sonobot ensemble ensemble --out runs/ensemble3_sweep_still \
    --sweep-force 3 --sweep-period 8 --sweep-still-speed 5 --sweep-still-window 2
one() {
  local tag="$1"; shift
  env SONOBOT_NATIVE_KERNELS=1 "$@" sonobot experiment robustness --trials 10 --seed 5000 --policy runs/ensemble3_sweep_still \
      --methods ours --ease-press --us-centre --phantoms phantom2 --conditions interference-moved \
      --out-dir "runs/kernels_s25/first10/$tag" --cache-dir "runs/kernels_s25/first10/$tag/cache" > /dev/null 2>&1
  python results/kernels_s25/compare.py seeds "runs/kernels_s25/first10/$tag" "$*"
}
{
one native
one blas OPENBLAS_CORETYPE=Haswell
one dnnl ONEDNN_MAX_CPU_ISA=AVX2
one both OPENBLAS_CORETYPE=Haswell ONEDNN_MAX_CPU_ISA=AVX2
one zen OPENBLAS_CORETYPE=Zen ONEDNN_MAX_CPU_ISA=AVX2
one npy ONEDNN_MAX_CPU_ISA=AVX2 NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR"
one aten ONEDNN_MAX_CPU_ISA=AVX2 ATEN_CPU_CAPABILITY=avx2
one mkl OPENBLAS_CORETYPE=Haswell ONEDNN_MAX_CPU_ISA=AVX2 MKL_CBWR=AVX2
} > results/kernels_s25/first10.txt
