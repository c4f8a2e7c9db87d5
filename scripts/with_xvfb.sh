#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Runs a command under a private Xvfb on a random free display, and only once
# a client can connect to it. (xvfb-run -a always tries :99 first, so
# concurrent jobs race for it; a reused low display can meet a socket a
# previous server is still removing.)
#   with_xvfb.sh COMMAND [ARGS...]
set -u
can_connect() {
  DISPLAY=":$1" /usr/bin/python3 - <<'PY' 2>/dev/null
import ctypes, sys
x11 = ctypes.cdll.LoadLibrary("libX11.so.6")
x11.XOpenDisplay.restype = ctypes.c_void_p
d = x11.XOpenDisplay(None)
if d:
    x11.XCloseDisplay(ctypes.c_void_p(d))
sys.exit(0 if d else 1)
PY
}
xpid=""
trap '[ -n "$xpid" ] && { kill "$xpid" 2>/dev/null; wait "$xpid" 2>/dev/null; }' EXIT
for _ in $(seq 20); do
  n=$(( 200 + RANDOM % 700 ))
  [ -e "/tmp/.X$n-lock" ] || [ -e "/tmp/.X11-unix/X$n" ] && continue
  # -noreset: by default Xvfb resets when its last client leaves, and a
  # client connecting during the reset fails ("bad X server connection").
  Xvfb ":$n" -screen 0 1280x1024x24 -nolisten tcp -noreset 2>/dev/null &
  xpid=$!
  for _ in $(seq 100); do
    kill -0 "$xpid" 2>/dev/null || break
    can_connect "$n" && break 2
    sleep 0.1
  done
  kill "$xpid" 2>/dev/null
  wait "$xpid" 2>/dev/null
  xpid=""
done
if [ -z "$xpid" ]; then
  echo "with_xvfb.sh: no Xvfb could be started" >&2
  exit 1
fi
export DISPLAY=":$n"
"$@"
exit $?
