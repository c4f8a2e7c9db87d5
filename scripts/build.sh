#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Configures and builds CellProjection in build/ (VTK module, Python wrapping,
# tests; the CUDA backend when nvcc is found). Usage: scripts/build.sh [cmake args]
set -euo pipefail
cd "$(dirname "$0")/.."
cuda=OFF
if [ -f engine/src/CudaBackend.cu ] && { command -v nvcc >/dev/null 2>&1 || [ -x /usr/local/cuda/bin/nvcc ]; }; then
  cuda=ON
  export PATH="$PATH:/usr/local/cuda/bin"
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DCELLPROJ_ENABLE_CUDA="${CELLPROJ_ENABLE_CUDA:-$cuda}" "$@"
cmake --build build -j"$(nproc)"
