# SPDX-License-Identifier: BSD-3-Clause
# Sourced by the device scripts that run programs built here (prepare.sh
# --prebuilt): Debian's Highway libraries, carried in .device/hwy, go on the
# library path, since the GPU machine has none.
for d in "$PWD"/.device/hwy/lib/*/; do
  [ -d "$d" ] && export LD_LIBRARY_PATH="${d%/}${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
done
