#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root (issue 18, item 3): how
# the CUDA backend's frame time and device memory grow with the number of
# tetrahedra (the benchmark's wavelet at extents SCALE_EXTENTS, 1024^2) and
# with the image size (the 1.31M mesh at SCALE_SIZES), with the bench_gpu
# that scripts/device/prepare_peers.sh carries in .gpupeers/bin. Device
# memory: bench_gpu's own count and the card's peak in use (nvidia-smi,
# sampled every 100 ms), the mesh included.
# When .gpuvtk/a.tar.xz comes along it is unpacked into /tmp/cellproj-rt
# first, for a following call of run_gpu_peers.sh on the same machine.
# Files in $OUT: gpu.txt, scale.md, scale.log, scale-summary.txt.
#   DEADLINE: seconds the whole script may take (default 480)
#   SCALE_BILLION=1: the billion-tetrahedron mesh too, last
#   SCALE_STREAM=1 (or billion, or larger: that half alone): streaming
#   (MeshResidency): the billion mesh resident and
#   with an 8 GiB mesh budget (images compared), then a mesh whose resident
#   form (36 B a tetrahedron, 32 B a vertex) is larger than the card: 2.16
#   billion tetrahedra (extent 378, 92 GB) on an 80 GB card, 3.48 billion
#   (extent 443, 147 GB) on a larger one; STREAM_EXTENT picks another
#   SCALE_EXTENTS="", SCALE_SIZES="": leave those runs out
#   BENCH_GPU=program: that bench_gpu instead of .gpupeers/bin's
set -uo pipefail
deadline=${DEADLINE:-480}
summary_name=scale-summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
if [ -f .gpuvtk/a.tar.xz ]; then
  mkdir -p /tmp/cellproj-rt && tar -C /tmp/cellproj-rt -xJf .gpuvtk/a.tar.xz &&
    note "VTK runtime part a unpacked into /tmp/cellproj-rt"
fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv >"$OUT/gpu.txt" 2>&1
note "GPU: $(sed -n 2p "$OUT/gpu.txt")"
bin=/tmp/cellproj-scale
mkdir -p "$bin"
if [ -n "${BENCH_GPU:-}" ]; then
  cp "$BENCH_GPU" "$bin/bench_gpu"
  # shellcheck source=scripts/device/hwy_env.sh
  . scripts/device/hwy_env.sh
else
  xz -dc .gpupeers/bin/bench_gpu.xz >"$bin/bench_gpu" && chmod +x "$bin/bench_gpu" ||
    { note "no bench_gpu in .gpupeers/bin (scripts/device/prepare_peers.sh)"; exit 1; }
fi
export LD_LIBRARY_PATH="$PWD/.gpupeers/bin/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
md="$OUT/scale.md"
: >"$md"
# one LABEL ARGS...: a bench_gpu run within what is left of the deadline,
# its table and the card's peak memory in use appended to scale.md.
one() {
  local label=$1 t
  shift
  t=$(left "${cap:-240}")
  [ "$t" -lt 20 ] && { note "$label: skipped, deadline"; return; }
  nvidia-smi --query-gpu=memory.used --format=csv,noheader,nounits -lms 100 >"$bin/mem" 2>/dev/null &
  local smi=$! start
  start=$(date +%s)
  timeout "$t" "$bin/bench_gpu" --cpu-frames 0 --budgets 0 --hires 0 --out "$bin/table.md" "$@" \
    >>"$OUT/scale.log" 2>&1
  local rc=$?
  kill "$smi" 2>/dev/null
  wait "$smi" 2>/dev/null
  local peak
  peak=$(sort -n "$bin/mem" | tail -1)
  note "$label: rc=$rc in $(($(date +%s) - start)) s, card's peak memory in use ${peak:-?} MiB"
  { echo "### $label (rc $rc, card's peak memory in use ${peak:-?} MiB)"; echo
    [ "$rc" -eq 0 ] && sed -n '3,$p' "$bin/table.md"; echo; } >>"$md"
}
for e in ${SCALE_EXTENTS-32 64 128 200}; do
  one "extent $e, 1024^2" --extents "$e" --res 1024 --frames 5 --bytes 1
done
for r in ${SCALE_SIZES-512 2048 4096}; do
  one "extent 32, ${r}^2" --extents 32 --res "$r" --frames 5
done
# The billion-tetrahedron mesh last (extent 292: 995.8M), while time is left.
[ -n "${SCALE_BILLION:-}" ] && one "extent 292, 1024^2" --extents 292 --res 1024 --frames 3 --bytes 1
stream=${SCALE_STREAM:-}
if [ "$stream" = 1 ] || [ "$stream" = billion ]; then
  one "extent 292, 1024^2, mesh budget default and 8 GiB" --extents 292 --res 1024 --frames 3 \
    --mesh-budgets 0,8192
fi
if [ "$stream" = 1 ] || [ "$stream" = larger ]; then
  card=$(nvidia-smi --query-gpu=memory.total --format=csv,noheader,nounits | head -1)
  e=${STREAM_EXTENT:-$([ "${card:-0}" -gt 100000 ] && echo 443 || echo 378)}
  cap=450 one "extent $e, 1024^2 (streamed; card $card MiB)" --extents "$e" --res 1024 --frames 1
fi
note "done in $(($(date +%s) - t0)) s"
