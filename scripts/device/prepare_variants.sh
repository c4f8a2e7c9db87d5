#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here: builds bench_gpu once per composite policy (engine/src/cuda/
# Tuning.cuh: CELLPROJ_COMPOSITE_WINDOW, _MIN_BLOCKS, _THREADS, _TILE) for sm_90
# into .device/variants/bench_gpu_<name>, for a same-call comparison on the
# GPU machine (bench/gpu/ARCHIVE.md, runs 4-10). Then call the device tool with
# carry [".device/variants"] and run each program with the same arguments.
#
#   prepare_variants.sh [name:window:blocks[:threads[:tile[:flags]]] ...]
#     (default: run 4's a b c d; threads per composite block, default 128;
#     tile: the width of a warp's tile of pixels, default 8; 0 for rows;
#     flags: more -D flags of other policies, space-separated, e.g.
#     -DCELLPROJ_RASTER_MIN_BLOCKS=7)
set -euo pipefail
cd "$(dirname "$0")/../.."
specs=("$@")
[ ${#specs[@]} -gt 0 ] || specs=(a:8:2 b:8:3 c:4:3 d:16:2)
rm -rf .device/variants
mkdir -p .device/variants
for spec in "${specs[@]}"; do
  IFS=: read -r name window blocks threads tile extra <<<"$spec"
  dir="build-variant-$name"
  flags="-DCELLPROJ_COMPOSITE_WINDOW=$window -DCELLPROJ_COMPOSITE_MIN_BLOCKS=$blocks"
  flags="$flags -DCELLPROJ_COMPOSITE_THREADS=${threads:-128} -DCELLPROJ_COMPOSITE_TILE=${tile:-8}"
  flags="$flags ${extra:-}"
  cmake --preset engine-only -B "$dir" -DCELLPROJ_GTEST_DIR="${GTEST_SOURCES:-/usr/src/googletest}" \
    "-DCMAKE_CUDA_FLAGS=$flags" >/dev/null
  cmake --build "$dir" -j"$(nproc)" --target bench_gpu >/dev/null
  cp "$dir/bin/bench_gpu" ".device/variants/bench_gpu_$name"
done
strip .device/variants/*
du -sh .device/variants
