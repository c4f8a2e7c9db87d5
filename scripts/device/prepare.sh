#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here (not on the GPU machine): copies what the GPU machine needs and
# cannot fetch into the ignored folder .device/ -- GoogleTest's sources, from
# Debian's googletest package. Then call the device tool with
# carry: [".device"] and command: scripts/device/run_gpu_tests.sh
#
#   prepare.sh [--prebuilt BUILD_DIR]
# --prebuilt also copies BUILD_DIR/bin's test and benchmark programs (a
# build made here with the preset engine-only, for sm_90) into .device/bin,
# so the GPU machine can skip its build (PREBUILT=.device/bin run_gpu_tests.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
src=${GTEST_SOURCES:-/usr/src/googletest}
if [ ! -f "$src/CMakeLists.txt" ]; then
  echo "no GoogleTest sources at $src (apt-get install googletest)" >&2
  exit 1
fi
rm -rf .device/googletest .device/bin
mkdir -p .device
cp -r "$src" .device/googletest
if [ "${1:-}" = "--prebuilt" ]; then
  mkdir -p .device/bin
  for p in CellProjectionEngineTests CellProjectionMemoryTests bench_gpu cellproj_sort_last; do
    [ -x "$2/bin/$p" ] && cp "$2/bin/$p" .device/bin/
  done
  # Symbols off: the programs and the VTK archive must fit one call's carry.
  strip .device/bin/*
fi
du -sh .device
