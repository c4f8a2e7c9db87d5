#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The engine's and the VTK module's C++ tests built with AddressSanitizer
# and UndefinedBehaviorSanitizer (build-asan/): any memory error, leak or
# undefined behaviour fails the run. Python tests are left out (the
# interpreter is not built with the sanitizers); CUDA is off (the device
# code is checked with compute-sanitizer on the GPU machine instead).
#   scripts/test_sanitizers.sh [ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCELLPROJ_SANITIZE=ON \
  -DCELLPROJ_ENABLE_CUDA=OFF -DCELLPROJ_WRAP_PYTHON=OFF > build-asan.log
cmake --build build-asan -j"$(nproc)" >> build-asan.log
# Mesa's software OpenGL driver is loaded for the process's life: otherwise
# libGL unloads it at exit, before LeakSanitizer looks, and the blocks its
# globals still point to (allocated once at start-up) show up as leaks from
# an unknown module that no suppression can name. With the driver loaded
# first, ASan's link-order check has to be told that this is intended.
dri=/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so
[ -f "$dri" ] && export LD_PRELOAD="$dri"
# LeakSanitizer: only the allocations listed, with why, in scripts/lsan.supp.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:verify_asan_link_order=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
cd build-asan
# Not the soak test: ASan's quarantine holds freed memory back on purpose,
# so resident memory grows there by design (the regular build runs it).
../scripts/with_xvfb.sh ctest --output-on-failure -j"$(nproc)" --timeout 900 -LE "python|multigpu|soak" "$@"
