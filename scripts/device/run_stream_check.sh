#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root, with the programs that
# `scripts/device/prepare.sh --prebuilt build` packed (xz) into .device/bin
# and the bench_gpu of the commit before as .device/bin/bench_gpu_old.xz
# (issue 18, items 2-4), in one call when calls are scarce, most telling
# step first:
#   1. the engine tests' CUDA cases (the streamed pipeline against Serial
#      among them), and memcheck on the streaming and pass tests;
#   2. the billion-tetrahedron mesh resident and streamed through an 8 GiB
#      mesh budget: the two images compared on the card (run_gpu_scale.sh);
#   3. a mesh whose resident form is larger than the card (run_gpu_scale.sh);
#   4. bench_gpu at 1.31M and 10.5M tetrahedra, this build and the old one.
# Files in $OUT: stream-summary.txt, scale.md, scale.log, tests.log,
# sanitizer.log, bench.md, bench-old.md, gpu.txt.
#   DEADLINE: seconds the whole script may take (default 560)
set -uo pipefail
deadline=${DEADLINE:-560}
summary_name=stream-summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
export PATH="$PATH:/usr/local/cuda/bin"
bin=.device/bin
for f in "$bin"/*.xz; do [ -f "$f" ] && xz -d -f "$f"; done
chmod +x "$bin"/* 2>/dev/null
# shellcheck source=scripts/device/hwy_env.sh
. scripts/device/hwy_env.sh
scale() {
  local t=$1
  shift
  [ "$(left "$t")" -lt 30 ] && { note "scale $*: skipped, deadline"; return; }
  env "$@" SCALE_EXTENTS="" SCALE_SIZES="" BENCH_GPU="$bin/bench_gpu" DEADLINE="$(left "$t")" \
    bash scripts/device/run_gpu_scale.sh >>"$OUT/scale.log" 2>&1
  cat "$OUT/scale-summary.txt" >>"$summary"
}

# 1. The CUDA cases, then memcheck on what streams and what passes.
start=$(date +%s)
timeout "$(left 120)" "$bin/CellProjectionEngineTests" --gtest_color=no \
  --gtest_filter='*cuda*:*Cuda*:Plan*' >"$OUT/tests.log" 2>&1
note "CUDA cases rc=$? in $(($(date +%s) - start)) s: $(grep -E '^\[  (PASSED|FAILED) ' "$OUT/tests.log" | tr '\n' ' ')"
grep -E '^\[  FAILED  \]' "$OUT/tests.log" | tee -a "$summary"
note "largest CUDA-vs-Serial difference: $(grep -o '^\[cuda\] max |diff| [0-9.e+-]*' "$OUT/tests.log" | awk '{print $4}' | sort -g | tail -1)"
start=$(date +%s)
timeout "$(left 60)" compute-sanitizer --tool memcheck --error-exitcode 3 "$bin/CellProjectionEngineTests" \
  --gtest_color=no --gtest_filter='*Streams/cuda:*SubPixel*/cuda:*SmallBudget*/cuda:*CameraInside*/cuda' \
  >"$OUT/sanitizer.log" 2>&1
note "memcheck rc=$? in $(($(date +%s) - start)) s: $(grep -E 'ERROR SUMMARY' "$OUT/sanitizer.log" | tail -1)"

# 2. Resident against streamed, the billion mesh.
scale 150 SCALE_STREAM=billion
cp "$OUT/scale.md" "$OUT/scale-billion.md" 2>/dev/null

# 3. Larger than the card.
scale 400 SCALE_STREAM=larger
cat "$OUT/scale-billion.md" "$OUT/scale.md" >"$OUT/scale-all.md" 2>/dev/null &&
  mv "$OUT/scale-all.md" "$OUT/scale.md" && rm -f "$OUT/scale-billion.md"

# 4. This build against the one before, same card, same call.
for b in bench_gpu bench_gpu_old; do
  start=$(date +%s)
  timeout "$(left 60)" "$bin/$b" --extents 32,64 --res 1024 --frames 12 --cpu-frames 0 --budgets 0 \
    --hires 0 --bytes 1 >"$OUT/${b/bench_gpu/bench}.md" 2>>"$OUT/scale.log"
  note "$b rc=$? in $(($(date +%s) - start)) s"
  cat "$OUT/${b/bench_gpu/bench}.md" >>"$summary"
done
mv "$OUT/bench_old.md" "$OUT/bench-old.md" 2>/dev/null
note "done in $(($(date +%s) - t0)) s"
cat "$summary"
