#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Install what the ParaView plugin build and its tests need (Debian 12, 13
# or sid).
#
#   scripts/setup_paraview.sh [PREFIX]
#
# - paraview + paraview-dev from apt, WITHOUT recommends: paraview
#   recommends python3-paraview, which on Debian 12 and 13 (ParaView 5.11 and
#   5.13, each with its own VTK) conflicts with python3-vtk9 and would remove
#   libvtk9-dev / python3-vtk9 that the plain VTK build needs.
# - There python3-paraview is fetched with `apt-get download` and unpacked
#   with `dpkg -x` into PREFIX (default: <repo>/build-deps/paraview-python),
#   so it never touches the system's python3-vtk9. Use it with
#     PYTHONPATH=PREFIX/usr/lib/python3/dist-packages pvbatch ...
#   On sid ParaView 6.1 is built on Debian's VTK 9.6 and python3-paraview
#   depends on python3-vtk9: it is installed as usual.
# - xvfb/xauth for headless rendering, openmpi for mpiexec.
#
# Prints the PYTHONPATH to use on its last line.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${1:-$repo/build-deps/paraview-python}"
mkdir -p "$prefix"
prefix="$(cd "$prefix" && pwd)"

sudo_cmd=()
if [ "$(id -u)" != 0 ]; then sudo_cmd=(sudo); fi

apt_install() {
  # apt may be locked by another install: retry for a while.
  local i
  for i in $(seq 1 30); do
    if "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive \
        apt-get install -y --no-install-recommends "$@"; then
      return 0
    fi
    echo "apt-get install failed (lock?), retry $i/30" >&2
    sleep 10
  done
  return 1
}

need=()
for pkg in paraview paraview-dev python3-dev xvfb xauth openmpi-bin; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" \
    || need+=("$pkg")
done
if [ "${#need[@]}" -gt 0 ]; then
  if ! apt-cache show paraview-dev >/dev/null 2>&1; then
    "${sudo_cmd[@]}" apt-get update
  fi
  apt_install "${need[@]}"
fi

has_simple() { [ -f "$1/paraview/simple.py" ] || [ -f "$1/paraview/simple/__init__.py" ]; }
site="$prefix/usr/lib/python3/dist-packages"
# (Read into a variable first: grep -q under pipefail would fail the pipe.)
conflicts=$(apt-cache show python3-paraview 2>/dev/null | sed -n 's/^Conflicts: //p')
if [[ "$conflicts" != *python3-vtk9* ]]; then
  # --no-remove: never trade the plain build's python3-vtk9 for it.
  dpkg-query -W -f='${Status}' python3-paraview 2>/dev/null | grep -q "install ok installed" \
    || apt_install --no-remove python3-paraview
  site=/usr/lib/python3/dist-packages
elif ! has_simple "$site"; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  chmod a+rwx "$tmp"  # let apt's _apt user write the download
  # The same build as the installed paraview (the CMake package expects it).
  version="$(dpkg-query -W -f='${Version}' paraview)"
  (cd "$tmp" && apt-get download "python3-paraview=$version")
  dpkg -x "$tmp"/python3-paraview_*.deb "$prefix"
fi
if ! has_simple "$site"; then
  echo "setup_paraview.sh: ParaView's Python modules (paraview.simple) not found in $site" >&2
  exit 1
fi
echo "PYTHONPATH=$site"
