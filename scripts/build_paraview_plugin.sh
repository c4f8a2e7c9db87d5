#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Builds the ParaView 5.11 plugin in build-pv/ (its own configuration: the
# plugin builds the same vtkCellProjectionMapper sources against ParaView's VTK).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_paraview.sh
cmake -S . -B build-pv -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DCELLPROJ_BUILD_PARAVIEW_PLUGIN=ON "$@"
cmake --build build-pv -j"$(nproc)"
