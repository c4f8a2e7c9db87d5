#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The whole test suite (engine, VTK regression, Python, bad input, package,
# ParaView plugin) on another Debian release, in a chroot made from scratch:
#
#   scripts/test_in_debian.sh trixie|sid|bookworm
#
# Makes build-chroot/SUITE with scripts/debian_chroot.sh (Debian's essential
# packages only), copies this working tree into it, and runs scripts/test.sh
# there, then scripts/render.sh, so the install step, the build, the tests and
# the main job are those of a fresh machine of that release. Deprecated VTK and ParaView calls in the project's
# own files are errors there (CELLPROJ_WERROR_DEPRECATED). The sanitizer pass
# runs on the host only (CELLPROJ_WITH_SANITIZERS=1 to add it here).
# CELLPROJ_REUSE_CHROOT=1 keeps an existing chroot and its build trees.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
suite=${1:?usage: test_in_debian.sh SUITE (trixie, sid, bookworm)}
cd "$repo"
root=$(bash scripts/debian_chroot.sh dir "$suite")
start=$(date +%s)
fresh=--fresh
[ "${CELLPROJ_REUSE_CHROOT:-0}" = 1 ] && fresh=
bash scripts/debian_chroot.sh make "$suite" $fresh
echo "test_in_debian.sh: chroot ready after $(( $(date +%s) - start )) s"
mkdir -p "$root/src"
git ls-files -co --exclude-standard -z | tar --null -cf - -T - | tar -xf - -C "$root/src"
# Both of the README's commands: every test, then the main job (which
# reuses the build and must write the bundled brain's image).
bash scripts/debian_chroot.sh run "$suite" /bin/bash -c \
  "cd /src && CELLPROJ_WITH_SANITIZERS=${CELLPROJ_WITH_SANITIZERS:-0} bash scripts/test.sh \
     -DCELLPROJ_WERROR_DEPRECATED=ON && rm -f cellprojection.png && bash scripts/render.sh \
     && test -s cellprojection.png"
echo "test_in_debian.sh: $suite passed in $(( $(date +%s) - start )) s"
