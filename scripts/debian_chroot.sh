#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Makes a Debian chroot of a given suite from scratch and runs a command in it.
#
#   scripts/debian_chroot.sh make SUITE [--fresh]   make build-chroot/SUITE (or
#                                                   CELLPROJ_CHROOT_DIR/SUITE); a ready
#                                                   one is kept unless --fresh
#   scripts/debian_chroot.sh dir  SUITE             print where that chroot is
#   scripts/debian_chroot.sh run  SUITE CMD...      run CMD as root inside it
#
# Needs root and mmdebstrap (installed here if missing). The chroot holds only
# Debian's essential packages, ca-certificates and apt: the project's own
# install step (scripts/install_deps.sh) runs inside it, so that step is tested
# on each release. The archive these machines reach is a snapshot, so the
# suites' Release files may be past Valid-Until; apt is told not to check it.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
mode=${1:?usage: debian_chroot.sh make|dir|run SUITE ...}
suite=${2:?usage: debian_chroot.sh make|dir|run SUITE ...}
shift 2
mirror=${CELLPROJ_DEBIAN_MIRROR:-http://deb.debian.org/debian}
root_of() { echo "${CELLPROJ_CHROOT_DIR:-$repo/build-chroot}/$suite"; }

die() { echo "debian_chroot.sh: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || die "needs root (chroot and mounts)"

make_chroot() {
  local dir
  dir=$(root_of)
  if [ "${1:-}" != --fresh ] && [ -x "$dir/usr/bin/apt-get" ] && [ -f "$dir/.cellproj-ready" ]; then
    echo "chroot for $suite already at $dir"
    return 0
  fi
  if ! command -v mmdebstrap >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends mmdebstrap \
      || die "mmdebstrap is missing and could not be installed"
  fi
  # A clear message before a long download: is the suite there at all?
  if ! curl -fsS -o /dev/null --max-time 60 "$mirror/dists/$suite/Release" 2>/dev/null &&
     ! wget -q -O /dev/null --timeout=60 "$mirror/dists/$suite/Release" 2>/dev/null; then
    die "cannot reach $mirror/dists/$suite/Release (no network to the archive, or no suite '$suite')"
  fi
  # Never remove a chroot that still has the host's /dev or /proc bound in.
  if grep -q " $dir/" /proc/mounts; then
    die "$dir still has mounts (a run in progress?); not removing it"
  fi
  rm -rf --one-file-system "$dir"
  mkdir -p "$(dirname "$dir")"
  mmdebstrap --variant=apt --include=ca-certificates \
    --aptopt='Acquire::Check-Valid-Until "false"' \
    --aptopt='APT::Install-Recommends "false"' \
    "$suite" "$dir" "$mirror" || die "mmdebstrap could not make the $suite chroot (see above)"
  touch "$dir/.cellproj-ready"
}

mounts=()
unmount_all() {
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[i]}" 2>/dev/null || true; done
}

run_in_chroot() {
  local dir
  dir=$(root_of)
  [ -f "$dir/.cellproj-ready" ] || die "no $suite chroot at $dir: run 'debian_chroot.sh make $suite' first"
  mounts=()
  trap unmount_all EXIT
  local m
  for m in proc sys dev dev/pts dev/shm; do
    mkdir -p "$dir/$m"
    mount --bind "/$m" "$dir/$m"
    mounts+=("$dir/$m")
  done
  cp /etc/resolv.conf "$dir/etc/resolv.conf" 2>/dev/null || true
  chroot "$dir" /usr/bin/env -i HOME=/root TERM=dumb LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$@"
}

case "$mode" in
  make) make_chroot "$@" ;;
  dir) root_of ;;
  run) run_in_chroot "$@" ;;
  *) die "unknown mode '$mode' (make, dir or run)" ;;
esac
