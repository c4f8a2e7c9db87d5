#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root, after prepare.sh here:
# builds the engine alone (CMake preset engine-only, CUDA for sm_90), runs
# the engine tests (the CUDA backend against Serial among them), the CUDA
# tests again under compute-sanitizer, and the GPU benchmark. Logs go to
# $OUT (at most 8 files come back): gpu.txt, build.log, tests.log,
# sanitizer.log, bench.md, bench.log, sortlast.log, summary.txt.
#   BENCH_ARGS: arguments for bench_gpu (default: the full benchmark)
#   SKIP_SANITIZER=1, SKIP_BENCH=1: leave those out
#   NCU=1: also profile one frame's kernels with Nsight Compute (ncu.txt)
#   BASELINE=program: also run another bench_gpu build (e.g. one made with
#   -DCELLPROJ_PER_THREAD_RASTER) on the 1024^2 frames, for a same-card
#   comparison (appended to bench.log and summary.txt); BASELINE_ARGS: its
#   arguments (default: the 1024^2 frames of the full benchmark)
#   PREBUILT=.device/bin: use the programs prepare.sh --prebuilt carried
#   DEADLINE: seconds the whole script may take (default 560); each step's
#   timeout is cut to what is left, so logs come back within the call.
#   .gpuvtk/a.tar.xz carried (scripts/device/prepare_vtk.sh): unpacked into
#   /tmp/cellproj-rt for a following call of scripts/device/run_vtk_tests.sh
set -uo pipefail
deadline=${DEADLINE:-560}
summary_name=summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
export PATH="$PATH:/usr/local/cuda/bin"

if [ -f .gpuvtk/a.tar.xz ]; then
  mkdir -p /tmp/cellproj-rt && tar -C /tmp/cellproj-rt -xJf .gpuvtk/a.tar.xz &&
    note "VTK runtime part a unpacked into /tmp/cellproj-rt ($(du -sh /tmp/cellproj-rt | cut -f1))"
fi
nvidia-smi --query-gpu=name,memory.total,driver_version,clocks.max.sm,clocks.max.mem \
  --format=csv >"$OUT/gpu.txt" 2>&1
nproc >>"$OUT/gpu.txt"
note "GPU: $(sed -n 2p "$OUT/gpu.txt")"

build=${BUILD_DIR:-/tmp/cellproj-build}
bin="$build/bin"
if [ -n "${PREBUILT:-}" ]; then
  bin=$PREBUILT
  # Built on Debian: Highway's libraries come with .device/hwy.
  # shellcheck source=scripts/device/hwy_env.sh
  . scripts/device/hwy_env.sh
  note "using carried programs in $bin"
else
  gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  start=$(date +%s)
  if ! { cmake --preset engine-only -B "$build" "${gen[@]}" \
           -DCMAKE_CUDA_COMPILER="$(command -v nvcc)" \
           -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -DCMAKE_PREFIX_PATH="$PWD/.device/hwy" &&
         timeout "$(left 400)" cmake --build "$build" -j "$(nproc)" \
           --target CellProjectionEngineTests CellProjectionMemoryTests bench_gpu cellproj_sort_last; } >"$OUT/build.log" 2>&1; then
    note "build FAILED (build.log)"
    tail -40 "$OUT/build.log"
    exit 1
  fi
  note "built in $(( $(date +%s) - start )) s"
fi
tests="$bin/CellProjectionEngineTests"

start=$(date +%s)
timeout "$(left 200)" "$tests" --gtest_color=no >"$OUT/tests.log" 2>&1
rc=$?
note "engine tests rc=$rc in $(( $(date +%s) - start )) s: $(grep -E '^\[  (PASSED|FAILED) ' "$OUT/tests.log" | tr '\n' ' ')"
grep -E '^\[  FAILED  \]' "$OUT/tests.log" | tee -a "$summary"
# The CUDA cases by name (tests.log may not come back: at most 8 files do).
note "CUDA cases passed: $(grep -cE '^\[       OK \] .*cuda' "$OUT/tests.log"), skipped: $(grep -cE '^\[  SKIPPED \] .*cuda' "$OUT/tests.log")"
grep -E '^\[       OK \] .*(Invariance|Soak|BlendMode|Shading|ClipPlane).*cuda' "$OUT/tests.log" |
  sed 's/^/   /' | tee -a "$summary"
note "largest CUDA-vs-Serial difference: $(grep -o '^\[cuda\] max |diff| [0-9.e+-]*' "$OUT/tests.log" | awk '{print $4}' | sort -g | tail -1)"
for t in "$bin"/CellProjectionMemoryTests; do
  [ -x "$t" ] && timeout "$(left 60)" "$t" --gtest_color=no >>"$OUT/tests.log" 2>&1
done

if [ -z "${SKIP_SANITIZER:-}" ]; then
  start=$(date +%s)
  timeout "$(left 150)" compute-sanitizer --tool memcheck --leak-check full --error-exitcode 3 \
    "$tests" --gtest_color=no --gtest_filter='*CudaBackend*cuda*:*CudaBackendAvailability*' \
    >"$OUT/sanitizer.log" 2>&1
  rc=$?
  note "memcheck rc=$rc in $(( $(date +%s) - start )) s: $(grep -E 'ERROR SUMMARY' "$OUT/sanitizer.log" | tail -1)"
  start=$(date +%s)
  timeout "$(left 60)" compute-sanitizer --tool initcheck --error-exitcode 3 \
    "$tests" --gtest_color=no --gtest_filter='*CudaBackendTest.Perspective/cuda:*CameraInsideMesh/cuda:*SmallBudget*/cuda' \
    >>"$OUT/sanitizer.log" 2>&1
  rc=$?
  note "initcheck rc=$rc in $(( $(date +%s) - start )) s: $(grep -E 'ERROR SUMMARY' "$OUT/sanitizer.log" | tail -1)"
fi

if [ -z "${SKIP_BENCH:-}" ]; then
  start=$(date +%s)
  # shellcheck disable=SC2086
  timeout "$(left 300)" "$bin/bench_gpu" ${BENCH_ARGS:---extents 32,66 --res 1024 --frames 12 --cpu-frames 3 --budgets 0,1024 --hires 4096 --bytes 1} \
    --out "$OUT/bench.md" >"$OUT/bench.log" 2>&1
  note "bench rc=$? in $(( $(date +%s) - start )) s"
  cat "$OUT/bench.md" >>"$summary" 2>/dev/null
fi
# Several ranks on one GPU (the multi-GPU code path with the devices there
# are): sort-last over 2 and 4 "ranks", checked against one render.
if [ -z "${SKIP_SORTLAST:-}" ] && [ -x "$bin/cellproj_sort_last" ]; then
  for r in 2 4; do
    timeout "$(left 60)" "$bin/cellproj_sort_last" --ranks $r --cells 96 --size 1024 --frames 5 \
      --backend cuda --check >>"$OUT/sortlast.log" 2>&1
    note "sort-last $r ranks on $(nvidia-smi -L | wc -l) GPU(s): $(grep -E 'PASSED|FAILED' "$OUT/sortlast.log" | tail -1); $(grep -E 'speed-up' "$OUT/sortlast.log" | tail -1)"
  done
fi
if [ -n "${BASELINE:-}" ] && [ -x "$BASELINE" ]; then
  start=$(date +%s)
  timeout "$(left 120)" "$BASELINE" ${BASELINE_ARGS:---extents 32,64 --res 1024 --frames 12 --cpu-frames 0 --budgets 0,16384 --hires 0} \
    >"$OUT/baseline.md" 2>>"$OUT/bench.log"
  note "baseline $BASELINE rc=$? in $(( $(date +%s) - start )) s"
  cat "$OUT/baseline.md" >>"$summary"
  cat "$OUT/baseline.md" >>"$OUT/bench.log"
  rm -f "$OUT/baseline.md"
fi
if [ -n "${NCU:-}" ]; then
  start=$(date +%s)
  timeout "$(left 120)" ncu --section SpeedOfLight --section Occupancy --section LaunchStats \
    --section WarpStateStats --section MemoryWorkloadAnalysis --launch-count 24 \
    "$bin/bench_gpu" --extents 32 --res 1024 --frames 1 --cpu-frames 0 --budgets 16384 --hires 0 \
    >"$OUT/ncu.txt" 2>&1
  note "ncu rc=$? in $(( $(date +%s) - start )) s"
fi
cat "$summary"
