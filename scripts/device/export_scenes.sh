#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here, after scripts/build.sh (VTK_BUILD_DIR, default build, holds
# cellproj_bench_vtk): each SCENE (wavelet32, wavelet66, ... or brain, the
# bundled Data/mni152_t1_3mm.vtu) as cellproj_bench_vtk --export writes it at
# 1024^2 (OpenMP, offscreen, 5 rotated frames), packed by scene_transport.py
# into DEST/SCENE for a device call's carry.
#   export_scenes.sh DEST SCENE...
set -euo pipefail
cd "$(dirname "$0")/../.."
vtkbuild=${VTK_BUILD_DIR:-build}
[ -x "$vtkbuild/bin/cellproj_bench_vtk" ] || { echo "no $vtkbuild/bin/cellproj_bench_vtk" >&2; exit 1; }
dest=$1
shift
for s in "$@"; do
  case $s in
    brain) a=(--input Data/mni152_t1_3mm.vtu --scene brain) ;;
    wavelet[0-9]*) a=(--extent "${s#wavelet}") ;;
    *) echo "unknown scene $s" >&2; exit 1 ;;
  esac
  d=$(mktemp -d)
  xvfb-run -a "$vtkbuild/bin/cellproj_bench_vtk" "${a[@]}" --size 1024 --frames 5 --backends OpenMP \
    --peers none --offscreen 1 --export "$d" >/dev/null
  /usr/bin/python3 scripts/device/scene_transport.py pack "$d" "$dest/$s"
  rm -rf "$d"
done
