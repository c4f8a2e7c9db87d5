#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here (not on the GPU machine): copies what the GPU machine needs and
# cannot fetch into the ignored folder .device/ -- GoogleTest's sources, from
# Debian's googletest package, and Highway (libhwy-dev: headers, libraries
# and CMake package, as a prefix in .device/hwy) for the OpenMP backend's
# vector kernels, so that they run there on AVX-512 too. Then call the device tool with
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
rm -rf .device/googletest .device/bin .device/hwy
mkdir -p .device
cp -r "$src" .device/googletest
if [ -f /usr/include/hwy/highway.h ]; then
  lib=lib/$(gcc -print-multiarch)
  mkdir -p ".device/hwy/include" ".device/hwy/$lib"
  cp -r /usr/include/hwy .device/hwy/include/
  cp -a /usr/"$lib"/libhwy*.so* ".device/hwy/$lib/"
  mkdir -p ".device/hwy/$lib/cmake"
  cp -r /usr/"$lib"/cmake/hwy ".device/hwy/$lib/cmake/"
else
  echo "no Highway here (apt-get install libhwy-dev): the GPU machine builds scalar CPU kernels" >&2
fi
if [ "${1:-}" = "--prebuilt" ]; then
  mkdir -p .device/bin
  for p in CellProjectionEngineTests CellProjectionMemoryTests bench_gpu cpu_ceiling cellproj_sort_last; do
    [ -x "$2/bin/$p" ] && cp "$2/bin/$p" .device/bin/
  done
  # Symbols off: the programs and the VTK archive must fit one call's carry.
  strip .device/bin/*
fi
du -sh .device
