#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine (its 16 cores; no GPU needed), from the repository
# root after prepare.sh here: the OpenMP backend's scaling with threads on
# the 1.31M and 11.5M wavelets (bench_gpu --main openmp), threads pinned to
# cores. Builds the engine-only preset without CUDA (faster), then
# writes $OUT/cpu-scaling.md (frame times, speed-up and efficiency against
# one thread, then bench/cpu's cpu_ceiling at the same thread counts: what the
# machine's cores give code with nothing shared) and $OUT/cpu-scaling.log.
#   THREADS: thread counts (default "1 4 16"); EXTENTS (default "32 66");
#   RES (default 512); FRAMES (default 3, after bench_gpu's two warm-ups);
#   BENCH_GPU=program: a carried bench_gpu instead of building one (its
#   folder's cpu_ceiling with it).
#   BIND: OMP_PROC_BIND (default close, one thread a core; false: unpinned).
#   CPU_TARGET: the vector kernels' Highway target (bench_gpu --cpu-target,
#   e.g. AVX2; default the widest the CPU has).
set -uo pipefail
OUT=${OUT:-/tmp/cellproj-out}
mkdir -p "$OUT"
log="$OUT/cpu-scaling${CPU_TARGET:+-$CPU_TARGET}.log"
build=${BUILD_DIR:-/tmp/cellproj-cpu}
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
bench="$build/bin/bench_gpu"
ceiling="$build/bin/cpu_ceiling"
if [ -n "${BENCH_GPU:-}" ]; then
  # A carried build (prepare.sh --prebuilt): its Highway libraries are in .device/hwy.
  bench=$BENCH_GPU
  ceiling=$(dirname "$BENCH_GPU")/cpu_ceiling
  # shellcheck source=scripts/device/hwy_env.sh
  . scripts/device/hwy_env.sh
  : >"$log"
elif ! { cmake --preset engine-only -B "$build" "${gen[@]}" -DCELLPROJ_ENABLE_CUDA=OFF \
         -DCMAKE_POLICY_VERSION_MINIMUM=3.5 -DCMAKE_PREFIX_PATH="$PWD/.device/hwy" &&
       cmake --build "$build" -j "$(nproc)" --target bench_gpu cpu_ceiling; } >"$log" 2>&1; then
  echo "build FAILED"
  tail -30 "$log"
  exit 1
fi
for p in "$bench" "$ceiling"; do
  [ -x "$p" ] || { echo "no program at $p (carried ones are unpacked first: unxz .device/bin/*.xz)"; exit 1; }
done
threads=${THREADS:-1 4 16}
md="$OUT/cpu-scaling${CPU_TARGET:+-$CPU_TARGET}.md"
{
  echo "OpenMP backend, bench_gpu --main openmp${CPU_TARGET:+ --cpu-target $CPU_TARGET}, ${RES:-512}^2, median of ${FRAMES:-3} frame(s),"
  echo "OMP_PROC_BIND=${BIND:-close}; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "after two warm-ups; $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
  echo "($(lscpu 2>/dev/null | grep -E '^(Thread|Core|Socket|NUMA node)\(s\)' | tr -s ' ' | paste -sd ';'))"
  echo
  echo "| tets | threads | ms | speed-up vs 1 | efficiency | project ms | bin ms | tiles ms |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
} >"$md"
for e in ${EXTENTS:-32 66}; do
  one=
  for t in $threads; do
    row=$(OMP_NUM_THREADS=$t OMP_PROC_BIND=${BIND:-close} OMP_PLACES=cores "$bench" \
      --main openmp --extents "$e" --res "${RES:-512}" --frames "${FRAMES:-3}" --cpu-frames 0 \
      --budgets 0 --hires 0 --bytes 0 ${CPU_TARGET:+--cpu-target "$CPU_TARGET"} 2>>"$log")
    echo "E=$e threads=$t: $row" >>"$log"
    # The main table's row, then the CPU stages' row (bench_gpu's second table).
    main=$(echo "$row" | grep -m1 '^| [0-9]')
    stages=$(echo "$row" | grep '^| [0-9]' | tail -1)
    tets=$(echo "$main" | cut -d'|' -f2 | tr -d ' ')
    # The wall time's column by its name (bench_gpu's table has grown before).
    col=$(echo "$row" | grep -m1 '^| tets' | tr '|' '\n' | grep -n 'GPU ms (wall)' | cut -d: -f1)
    ms=$(echo "$main" | cut -d'|' -f"${col:-9}" | tr -d ' ')
    [ -z "$one" ] && one=$ms
    awk -v tets="$tets" -v t="$t" -v ms="$ms" -v one="$one" -v st="$stages" 'BEGIN {
      split(st, f, "|"); s = one / ms
      printf "| %s | %d | %.0f | %.2f | %.0f%% | %.1f | %.1f | %.1f |\n", tets, t, ms, s, 100 * s / t,
        f[5], f[6], f[7] }' >>"$md"
  done
done
{
  echo
  echo "The machine's ceiling (cpu_ceiling, same threads and binding):"
  echo
  OMP_PROC_BIND=${BIND:-close} OMP_PLACES=cores "$ceiling" --threads "$threads" 2>>"$log" ||
    echo "cpu_ceiling FAILED"
} >>"$md"
cat "$md"
