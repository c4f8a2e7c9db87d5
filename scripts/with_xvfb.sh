#!/usr/bin/env bash
# Runs a command under a private Xvfb. `Xvfb -displayfd` picks a free display
# itself, so concurrent runs (ctest -j, other jobs on the machine) cannot
# collide on one display number the way `xvfb-run -a` can.
#   with_xvfb.sh COMMAND [ARGS...]
set -u
dfile="$(mktemp)"
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$dfile" 2>/dev/null &
xpid=$!
trap 'kill "$xpid" 2>/dev/null; wait "$xpid" 2>/dev/null; rm -f "$dfile"' EXIT
for _ in $(seq 100); do
  [ -s "$dfile" ] && break
  sleep 0.1
done
if [ ! -s "$dfile" ]; then
  echo "with_xvfb.sh: Xvfb did not start" >&2
  exit 1
fi
export DISPLAY=":$(head -n 1 "$dfile")"
"$@"
exit $?
