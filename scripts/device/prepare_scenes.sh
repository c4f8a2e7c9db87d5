#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here (Debian 12, after scripts/build.sh, with the CUDA build in
# BUILD_DIR, default build-engine, and the VTK build in VTK_BUILD_DIR,
# default build): what scripts/device/run_gpu_scenes.sh needs on the GPU
# machine, in .device (one call's carry, with scripts/device/prepare.sh's
# Highway there):
#   .device/bin/bench_gpu.xz  the CUDA build's bench_gpu, stripped
#   .device/scenes/NAME       each scene of SCENES (default: brain), by
#                             scripts/device/export_scenes.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${BUILD_DIR:-build-engine}
vtkbuild=${VTK_BUILD_DIR:-build}
[ -x "$build/bin/bench_gpu" ] || { echo "no $build/bin/bench_gpu" >&2; exit 1; }
[ -d .device/hwy ] || echo "no .device/hwy (scripts/device/prepare.sh): bench_gpu will find no Highway there" >&2
mkdir -p .device/bin
rm -rf .device/scenes
strip -o .device/bin/bench_gpu "$build/bin/bench_gpu"
xz -6 -T0 -f .device/bin/bench_gpu
# shellcheck disable=SC2086 # SCENES is a list
VTK_BUILD_DIR=$vtkbuild scripts/device/export_scenes.sh .device/scenes ${SCENES:-brain}
du -sh .device
