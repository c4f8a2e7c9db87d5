#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine (its 16 cores; no GPU needed), from the repository
# root: two builds of the OpenMP backend side by side, on a quiet machine
# (the development VM's noise hides a change of less than 20-30%). Each
# case runs bench_gpu --main openmp of build A, then of build B, ROUNDS times
# in turn; the table keeps each build's fastest frame time (the median of
# its frames) and the ratio B / A. Files in $OUT: cpu-compare.md, .log.
#   A, B: the two bench_gpu programs (carried, e.g. .device/bin/bench_gpu_old
#   and .device/bin/bench_gpu from prepare.sh --prebuilt); unpacked first.
#   CASES: ";"-separated bench_gpu arguments, one case each (default: the
#   1.31M wavelet at 512² near and far, the 10.5M at 1024²)
#   ROUNDS (default 3); THREADS (default all cores); DEADLINE (default 400 s)
set -uo pipefail
deadline=${DEADLINE:-400}
summary_name=cpu-compare-summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
# shellcheck source=scripts/device/hwy_env.sh
. scripts/device/hwy_env.sh
prog_a=${A:?A: the bench_gpu of build A}
prog_b=${B:?B: the bench_gpu of build B}
for p in "$prog_a" "$prog_b"; do
  [ -x "$p" ] || { note "no program at $p (carried ones are unpacked first: unxz .device/bin/*.xz)"; exit 1; }
done
IFS=';' read -r -a cases <<<"${CASES:---extents 32 --res 512 --frames 6;--extents 32 --res 512 --frames 6 --zoom 0.3;--extents 64 --res 1024 --frames 3}"
threads=${THREADS:-$(nproc)}
md="$OUT/cpu-compare.md"
log="$OUT/cpu-compare.log"
: >"$log"
{
  echo "OpenMP backend, bench_gpu --main openmp, $threads threads (OMP_PROC_BIND=close), $(nproc) cores:"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "A = $prog_a, B = $prog_b; ${ROUNDS:-3} rounds of A then B, each build's fastest median frame"
  echo
  echo "| case | A ms | B ms | B / A | A tiles ms | B tiles ms |"
  echo "|---|---:|---:|---:|---:|---:|"
} >"$md"
# wall and tiles of one run: the main table's wall column and the CPU
# stages' table's last column (the columns found by name).
one() {
  local row col
  row=$(OMP_NUM_THREADS=$threads OMP_PROC_BIND=close OMP_PLACES=cores timeout "$(left 300)" "$1" \
    --main openmp --cpu-frames 0 --budgets 0 --hires 0 --bytes 0 $2 2>>"$log") # $2: the case's arguments, split
  echo "$1 $2: $row" >>"$log"
  col=$(echo "$row" | grep -m1 '^| tets' | tr '|' '\n' | grep -n 'GPU ms (wall)' | cut -d: -f1)
  echo "$(echo "$row" | grep -m1 '^| [0-9]' | cut -d'|' -f"${col:-12}" | tr -d ' ') $(echo "$row" |
    grep '^| [0-9]' | tail -1 | awk -F'|' '{gsub(/ /, "", $(NF-1)); print $(NF-1)}')"
}
for c in "${cases[@]}"; do
  best_a= best_b= tiles_a= tiles_b=
  for _ in $(seq "${ROUNDS:-3}"); do
    [ "$(left 60)" -lt 60 ] && { note "deadline: $c cut short"; break; }
    read -r ms tiles <<<"$(one "$prog_a" "$c")"
    if [ -n "$ms" ] && { [ -z "$best_a" ] || awk -v x="$ms" -v y="$best_a" 'BEGIN{exit !(x<y)}'; }; then
      best_a=$ms tiles_a=$tiles
    fi
    read -r ms tiles <<<"$(one "$prog_b" "$c")"
    if [ -n "$ms" ] && { [ -z "$best_b" ] || awk -v x="$ms" -v y="$best_b" 'BEGIN{exit !(x<y)}'; }; then
      best_b=$ms tiles_b=$tiles
    fi
  done
  awk -v c="$c" -v x="${best_a:-0}" -v y="${best_b:-0}" -v ta="${tiles_a:--}" -v tb="${tiles_b:--}" \
    'BEGIN { r = "-"; if (x > 0) r = sprintf("%.3f", y / x)
      printf "| `%s` | %.1f | %.1f | %s | %s | %s |\n", c, x, y, r, ta, tb }' >>"$md"
done
cat "$md"
