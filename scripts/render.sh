#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job: installs what is missing, builds, and renders the bundled
# brain with the best available backend (CUDA if a GPU is present, else
# OpenMP) to cellprojection.png. Extra arguments go to apps/cellproj_render.py.
set -euo pipefail
cd "$(dirname "$0")/.."
CELLPROJ_WITH_PARAVIEW=0 bash scripts/install_deps.sh
bash scripts/build.sh
PYTHONPATH="$PWD/build/lib/python3/dist-packages" \
  scripts/with_xvfb.sh /usr/bin/python3 apps/cellproj_render.py --backend auto --time "$@"
