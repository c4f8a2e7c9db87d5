#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root: the VTK regression tests
# (vtkRegressionTestImageThreshold against Testing/Data/Baseline) and the
# other VTK-level tests with Backend = CUDA (CELLPROJ_TEST_BACKEND=CUDA: a
# test fails if a frame falls back to the CPU). Needs the runtime that
# scripts/device/prepare_vtk.sh packs here: part a unpacked into
# /tmp/cellproj-rt by an earlier call on the same (still warm) machine
# (run_gpu_tests.sh with VTK_PART=a does it), part b carried by this call.
# Then the VTK-level benchmark (bench/vtk). Logs: $OUT/vtk-tests.log,
# $OUT/vtk-summary.txt, $OUT/vtk-bench*.md, the test images in
# $OUT/vtk-images.tar (per-test logs stay in /tmp/cellproj-vtk-tmp there).
set -uo pipefail
OUT=${OUT:-/tmp/cellproj-out}
mkdir -p "$OUT"
log="$OUT/vtk-tests.log"
summary="$OUT/vtk-summary.txt"
: >"$log"
: >"$summary"
# shellcheck source=scripts/device/vtk_runtime.sh
. scripts/device/vtk_runtime.sh || exit $?
export CELLPROJ_TEST_BACKEND=${VTK_TEST_BACKEND:-CUDA}
tests="$rt/bin/vtkCellProjectionMapperCxxTests"
tmp=/tmp/cellproj-vtk-tmp
mkdir -p "$tmp"
pass=0
fail=0
run() {
  local name=$1
  shift
  echo "=== $name" >>"$log"
  local one="$tmp/$name.log" ok=FAIL
  timeout 120 "$tests" "$@" >"$one" 2>&1 && ok=PASS
  cat "$one" >>"$log"
  [ $ok = PASS ] && pass=$((pass + 1)) || fail=$((fail + 1))
  echo "$ok $name: $(grep -hE '^Scene .*backend|backend used|ImageError|CELLPROJ_TEST_BACKEND' "$one" | sed 's/<[^>]*>//g' | tr '\n' ' ' | cut -c1-300)" >>"$summary"
}
# SKIP_VTK_TESTS=1: only the benchmark (a later call on the same machine).
if [ -z "${SKIP_VTK_TESTS:-}" ]; then
  for s in Wavelet Mandelbrot ThresholdNonConvex PerspectiveInside OpaqueSphere CellScalars; do
    run "$s" "TestCellProjection$s" -D "$PWD/Testing" -T "$tmp" -V "$PWD/Testing/Data/Baseline/TestCellProjection$s.png"
  done
  for t in NoCracks Progressive Properties Devices; do
    run "$t" "TestCellProjection$t" -D "$PWD/Testing" -T "$tmp"
  done
  for c in empty nontetra missing nonnumeric nan degenerate inverted badids nogpu; do
    run "BadInput-$c" TestCellProjectionBadInput "$c"
  done
fi
# The VTK-level benchmark: CUDA and OpenMP (all cores) beside the ray-cast
# mapper (all cores), same scene and image, in one run. VTK_BENCH_EXTENTS
# picks the meshes (32: 1.31M tetrahedra; 66: 11.5M, whose first ray-cast
# frame alone takes ~90 s). The 1.31M one runs again offscreen, and with
# VTK_BENCH_NVIDIA_GLX=1 also with the window on the GPU's OpenGL.
if [ -z "${SKIP_VTK_BENCH:-}" ] && [ -x "$rt/bin/cellproj_bench_vtk" ]; then
  # bench EXTENT TABLE [more arguments]: one comparison at 1024^2, within
  # LIMIT seconds (default 240).
  bench() {
    local e=$1 table=$2 frames="--frames 5 --raycast-frames 1"
    shift 2
    [ "$e" -le 32 ] && frames="--frames 10 --raycast-frames 3"
    # shellcheck disable=SC2086
    timeout "${LIMIT:-240}" "$rt/bin/cellproj_bench_vtk" --extent "$e" --size 1024 $frames \
      --backends CUDA,OpenMP --out "$OUT/vtk-bench-$table.md" "$@"
  }
  for e in ${VTK_BENCH_EXTENTS:-32 66}; do
    bench "$e" "$e"
  done >"$OUT/vtk-bench.log" 2>&1
  # The 1.31M bench offscreen (as pvbatch draws): no copy to the X server.
  LIMIT=150 bench 32 32-offscreen --offscreen 1 >>"$OUT/vtk-bench.log" 2>&1
  # VTK_BENCH_REPEAT=N: rounds 2..N of the 1.31M comparison, on screen then
  # offscreen, to show how much the ratio moves from run to run.
  for r in $(seq 2 "${VTK_BENCH_REPEAT:-1}"); do
    LIMIT=150 bench 32 "32-r$r" >>"$OUT/vtk-bench.log" 2>&1
    LIMIT=150 bench 32 "32-offscreen-r$r" --offscreen 1 >>"$OUT/vtk-bench.log" 2>&1
  done
  # The same 1.31M bench with the window drawn by the card's own OpenGL
  # (NVIDIA's GLX vendor library beside the carried Xvfb), as a user with
  # this GPU would have it; llvmpipe above is what the tests use.
  if [ -n "${VTK_BENCH_NVIDIA_GLX:-}" ]; then
    if [ -n "$nvidia_glx" ]; then
      LD_LIBRARY_PATH="$rt/lib:$nvidia_glx" __GLX_VENDOR_LIBRARY_NAME=nvidia LIMIT=150 \
        bench 32 32-nvidia-glx >>"$OUT/vtk-bench.log" 2>&1 ||
        echo "bench with NVIDIA's GLX failed (vtk-bench.log)" >>"$summary"
    else
      echo "no libGLX_nvidia.so.0 on this machine: no bench with the GPU's OpenGL" >>"$summary"
    fi
  fi
  cat "$OUT"/vtk-bench-*.md >>"$summary" 2>/dev/null
fi
kill "$xvfb" 2>/dev/null
(cd "$tmp" && ls ./*.png >/dev/null 2>&1 && tar -cf "$OUT/vtk-images.tar" ./*.png)
if [ -n "${SKIP_VTK_TESTS:-}" ]; then
  echo "VTK tests skipped (SKIP_VTK_TESTS)" | tee -a "$summary"
else
  echo "VTK tests with Backend = $CELLPROJ_TEST_BACKEND: $pass passed, $fail failed" | tee -a "$summary"
fi
[ "$fail" -eq 0 ]
