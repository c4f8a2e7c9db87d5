#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs what building, testing and running CellProjection needs on Debian
# 12 (bookworm), 13 (trixie) or sid (run as root, or with sudo available).
# Safe to run again. The release is read from /etc/os-release.
set -euo pipefail
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
# shellcheck disable=SC1091
. /etc/os-release
release=${VERSION_CODENAME:-unknown}
case "${VERSION_ID:-}" in
  12) release=bookworm ;;
  13) release=trixie ;;
  "") [ "${ID:-}" = debian ] && release=sid ;;
esac
case "$release" in
  bookworm | trixie | sid) ;;
  *) echo "install_deps.sh: Debian 12, 13 or sid expected, found '${PRETTY_NAME:-unknown}'" >&2
     exit 1 ;;
esac
echo "install_deps.sh: Debian $release"
packages=(
  build-essential cmake ninja-build pkg-config
  libvtk9-dev python3-vtk9 python3-dev # VTK (9.1, 9.3 or 9.6) and its Python
  googletest libgtest-dev              # engine unit tests
  libhwy-dev                           # Highway: the OpenMP backend's SIMD kernels
  xvfb xauth                           # a display for rendering
  python3-venv python3-pip             # the package's pip install test
)
if [ "$release" != bookworm ]; then
  # Debian 12 has neither; its package test gets scikit-build-core from PyPI
  # and has no PyVista.
  packages+=(python3-pyvista python3-scikit-build-core)
fi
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
