#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here (Debian 12, after scripts/build.sh with CUDA and
# scripts/device/prepare_vtk.sh): packs what the GPU peers comparison
# (issue 18) needs on the GPU machine besides the VTK runtime, in two
# folders that travel with different calls (each call carries 64 MiB):
#   .gpupeers/bin  bench_gpu (xz) and the Highway libraries it links, for
#                  scripts/device/run_gpu_scale.sh (call 1, with part a of
#                  the VTK runtime)
#   .gpupeers/whl  the pynari wheel (ANARI with the Barney device; Python
#                  3.12), for scripts/device/run_gpu_peers.sh (call 2, with
#                  part b). 1.3.2 is the newest Linux wheel with Barney's
#                  CUDA/OptiX kernels: 1.4.0's manylinux wheel holds only its
#                  CPU (embree) back end.
#   .gpupeers/carry  with --scenes: the three scenes exported here by
#                  cellproj_bench_vtk (OpenMP, offscreen) and packed by
#                  scene_transport.py, for BARNEY_ONLY=1 run_gpu_peers.sh,
#                  which then needs no VTK runtime.
#   PYNARI_WHEEL=FILE uses a wheel already here instead of fetching it.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${BUILD_DIR:-build}
[ -x "$build/bin/bench_gpu" ] || { echo "no $build/bin/bench_gpu: run scripts/build.sh first" >&2; exit 1; }
grep -q 'CELLPROJ_ENABLE_CUDA:BOOL=ON' "$build/CMakeCache.txt" ||
  { echo "$build was configured without CUDA" >&2; exit 1; }
rm -rf .gpupeers/bin .gpupeers/whl
[ "${1:-}" = "--scenes" ] && rm -rf .gpupeers/carry
mkdir -p .gpupeers/bin/lib .gpupeers/whl
strip -o .gpupeers/bin/bench_gpu "$build/bin/bench_gpu"
xz -6 -T0 .gpupeers/bin/bench_gpu
ldd "$build/bin/bench_gpu" | awk '/libhwy/ {print $3}' | xargs -r -I{} cp -L {} .gpupeers/bin/lib/
if [ -n "${PYNARI_WHEEL:-}" ]; then
  cp "$PYNARI_WHEEL" .gpupeers/whl/
else
  python3 -m pip download --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    --platform manylinux_2_34_x86_64 -d .gpupeers/whl pynari==1.3.2
fi
if [ "${1:-}" = "--scenes" ]; then
  VTK_BUILD_DIR=$build scripts/device/export_scenes.sh .gpupeers/carry wavelet32 brain wavelet66
fi
du -sh .gpupeers/*
