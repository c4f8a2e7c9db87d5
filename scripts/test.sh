#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The test command: installs what is missing, builds, runs every test
# (engine unit tests, VTK regression tests, Python, bad input, fuzz and soak,
# the C++ tests again under ASan and UBSan, ParaView plugin) under a
# virtual display. Arguments go to both CMake configurations.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh "$@"
if [ "${CELLPROJ_WITH_PARAVIEW:-1}" = 1 ] && [ -f cmake/ParaViewPlugin.cmake ]; then
  bash scripts/build_paraview_plugin.sh "$@"
fi
# A private X server (Xvfb -displayfd): xvfb-run -a can race other jobs for
# one display number.
cd build
../scripts/with_xvfb.sh ctest --output-on-failure -j"$(nproc)" --timeout 600
# The C++ tests again with AddressSanitizer and UndefinedBehaviorSanitizer
# (CELLPROJ_WITH_SANITIZERS=0 leaves them out).
if [ "${CELLPROJ_WITH_SANITIZERS:-1}" = 1 ]; then
  (cd .. && bash scripts/test_sanitizers.sh)
fi
if [ -d ../build-pv ]; then
  # The plugin's tests start their own Xvfb (scripts/with_xvfb.sh).
  cd ../build-pv
  # One retry: pvbatch occasionally loses its fresh X server at start-up
  # ("bad X server connection"), which says nothing about the plugin.
  ctest --output-on-failure -L paraview --timeout 600 --repeat until-pass:2
fi
