#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root (issue 18, item 1): the
# CUDA backend's stages on each scene that scripts/device/prepare_scenes.sh
# carried in .device/scenes (the brain: a mesh of a user's, its colour map
# and cameras as the VTK benchmark has them), then on the 1.31M wavelet, at
# 1024^2 in the mapper's bytes mode: per stage device times, the records
# emitted against those composited, and the OpenMP frame's difference.
# Files in $OUT: gpu.txt, scenes.md, scenes.log, scenes-summary.txt.
#   DEADLINE: seconds the whole script may take (default 300)
#   FRAMES: timed frames a run (default 12)
set -uo pipefail
deadline=${DEADLINE:-300}
summary_name=scenes-summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
# shellcheck source=scripts/device/hwy_env.sh
. scripts/device/hwy_env.sh
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv >"$OUT/gpu.txt" 2>&1
note "GPU: $(sed -n 2p "$OUT/gpu.txt")"
work=/tmp/cellproj-scenes
mkdir -p "$work"
xz -dc .device/bin/bench_gpu.xz >"$work/bench_gpu" && chmod +x "$work/bench_gpu" ||
  { note "no .device/bin/bench_gpu.xz (scripts/device/prepare_scenes.sh)"; exit 1; }
md="$OUT/scenes.md"
: >"$md"
# one LABEL ARGS...: a bench_gpu run within what is left of the deadline,
# its table appended to scenes.md.
one() {
  local label=$1 t
  shift
  t=$(left 200)
  [ "$t" -lt 20 ] && { note "$label: skipped, deadline"; return; }
  timeout "$t" "$work/bench_gpu" --res 1024 --frames "${FRAMES:-12}" --cpu-frames 3 --budgets 0 \
    --hires 0 --bytes 1 --out "$work/table.md" "$@" >>"$OUT/scenes.log" 2>&1
  local rc=$?
  { echo "## $label (rc $rc): bench_gpu $*"; echo; cat "$work/table.md"; echo; } >>"$md"
  note "$label: rc $rc"
}
for d in .device/scenes/*/; do
  [ -d "$d" ] || continue
  s=$(basename "$d")
  /usr/bin/env python3 scripts/device/scene_transport.py unpack "$d" "$work/$s" ||
    { note "$s: cannot unpack"; continue; }
  one "$s" --scene "$work/$s" --image "$OUT/$s-gpu.ppm"
done
one wavelet32 --extents 32
note "done in $(($(date +%s) - t0)) s"
