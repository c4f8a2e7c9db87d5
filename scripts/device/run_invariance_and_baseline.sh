#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine after scripts/device/prepare.sh here and a copy of
# an earlier tree in .device/old (git archive REV | tar -x -C .device/old):
# builds that tree's bench_gpu, then runs
# run_gpu_tests.sh (engine tests with
# CUDA, the invariance and soak tests among them, compute-sanitizer, the
# benchmark) with the earlier bench_gpu as its same-card baseline.
set -uo pipefail
OUT=${OUT:-/tmp/cellproj-out}
mkdir -p "$OUT"
export PATH="$PATH:/usr/local/cuda/bin"
old=/tmp/cellproj-old
# A tree with the preset engine-only builds with it; an older one with its
# scripts/device/engine-only project.
( cd .device/old &&
  if [ -f CMakePresets.json ]; then
    cmake --preset engine-only -B "$old" -G Ninja -DCMAKE_CUDA_COMPILER="$(command -v nvcc)" \
      -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -DCELLPROJ_GTEST_DIR="$PWD/../googletest" \
      -DCMAKE_PREFIX_PATH="$PWD/../hwy"
  else
    cmake -S scripts/device/engine-only -B "$old" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CUDA_ARCHITECTURES=90 -DCMAKE_CUDA_COMPILER="$(command -v nvcc)" \
      -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -DCELLPROJ_GTEST_DIR="$PWD/../googletest"
  fi &&
  timeout 300 cmake --build "$old" -j "$(nproc)" --target bench_gpu ) >"$OUT/old-build.log" 2>&1 &
oldpid=$!
args=${BENCH_ARGS:---extents 32,66 --res 1024 --frames 12 --cpu-frames 0 --budgets 0 --hires 0 --bytes 1}
wait "$oldpid"
echo "== earlier tree's bench_gpu: $( [ -x $old/bin/bench_gpu ] && echo built || echo 'NOT built (old-build.log)')" >"$OUT/old.txt"
BASELINE="$old/bin/bench_gpu" BASELINE_ARGS="$args" BENCH_ARGS="$args" SKIP_SORTLAST=1 DEADLINE=${DEADLINE:-420} \
  bash scripts/device/run_gpu_tests.sh
cat "$OUT/old.txt"
