# SPDX-License-Identifier: BSD-3-Clause
# Sourced by the device scripts after they set deadline (seconds the whole
# script may take) and summary_name: $OUT (the folder whose files come back),
# a fresh summary file in it, note (a line to the screen and the summary) and
# left N (N, or the seconds left before the deadline if fewer), so that each
# step's timeout leaves the logs time to come back within the call.
t0=$(date +%s)
left() { local l=$((deadline - ($(date +%s) - t0))); [ "$l" -lt "$1" ] && echo "$l" || echo "$1"; }
OUT=${OUT:-/tmp/cellproj-out}
mkdir -p "$OUT"
summary="$OUT/$summary_name"
: >"$summary"
note() { echo "== $*" | tee -a "$summary"; }
