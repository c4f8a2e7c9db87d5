#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Regenerates Testing/Data/Baseline/TestCellProjection*.png: every scene of
# Testing/Cxx/CellProjectionScenes.cxx rendered by
# vtkUnstructuredGridVolumeRayCastMapper (vtkUnstructuredGridLinearRayIntegrator;
# the homogeneous integrator for cell scalars), or by the independent reference
# renderer where the ray-cast mapper cannot render the scene.
# Usage: scripts/make_baselines.sh [scene...]
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/bin/vtkCellProjectionMapperCxxTests ] || bash scripts/build.sh
xvfb-run -a build/bin/vtkCellProjectionMapperCxxTests MakeCellProjectionBaselines \
  "$PWD/Testing/Data/Baseline" "$@"
