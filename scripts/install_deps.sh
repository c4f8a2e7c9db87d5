#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs what building, testing and running CellProjection needs on Debian 12
# (run as root, or with sudo available). Safe to run again.
set -euo pipefail
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
packages=(
  build-essential cmake ninja-build pkg-config
  libvtk9-dev python3-vtk9             # VTK 9.1, its Python
  googletest libgtest-dev              # engine unit tests
  xvfb xauth                           # a display for rendering
)
if [ "${CELLPROJ_WITH_PARAVIEW:-1}" = 1 ]; then
  packages+=(paraview paraview-dev openmpi-bin)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
