#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run on the GPU machine, from the repository root (issue 18, item 1): this
# mapper's CUDA backend beside the GPU peers, on the same mesh, camera,
# transfer function and 1024^2 image, in one call:
#   - vtkProjectedTetrahedraMapper, drawn by the card's own OpenGL (NVIDIA's
#     GLX vendor library beside the carried Xvfb), and this mapper, both in
#     bench/vtk's cellproj_bench_vtk (which also checks the renderer string);
#   - Barney through ANARI (the pynari wheel), bench/gpu/peers/barney_peer.py,
#     on the scene cellproj_bench_vtk exports, at several samples per pixel,
#     each image's error against this mapper's.
# Scenes (PEER_SCENES): wavelet32 (1.31M tetrahedra), brain (the bundled
# 402k-tetrahedron MNI152), wavelet66 (11.5M).
# Needs the VTK runtime (scripts/device/prepare_vtk.sh: part a unpacked by an
# earlier call on the same machine, e.g. run_gpu_scale.sh; part b carried by
# this one) and .gpupeers/whl (scripts/device/prepare_peers.sh).
# BARNEY_ONLY=1: Barney alone, on the scenes prepare_peers.sh --scenes
# exported here and packed in .gpupeers/carry (with this mapper's image of
# an earlier card run as ours.png where it was copied in); no VTK runtime.
# Files in $OUT: peers-summary.txt, peers.md, peers.log, xvfb.log and
# peers-SCENE.tar (the images and barney.json of each scene).
#   DEADLINE: seconds the whole script may take (default 540)
set -uo pipefail
deadline=${DEADLINE:-540}
summary_name=peers-summary.txt
# shellcheck source=scripts/device/steps.sh
. scripts/device/steps.sh
if [ -z "${BARNEY_ONLY:-}" ]; then
  # shellcheck source=scripts/device/vtk_runtime.sh
  . scripts/device/vtk_runtime.sh || exit $?
fi
note "GPU: $(nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2>&1)"
# Barney's GPU back end needs the driver's OptiX library.
note "driver's OptiX: $(ldconfig -p | awk '/libnvoptix.so.1/ {print $NF; exit}')"
if [ -n "${BARNEY_ONLY:-}" ]; then
  :
elif [ -n "$nvidia_glx" ]; then
  export LD_LIBRARY_PATH="$rt/lib:$nvidia_glx" __GLX_VENDOR_LIBRARY_NAME=nvidia
else
  note "no libGLX_nvidia.so.0: the projected-tetrahedra mapper draws with llvmpipe, not the card"
fi
site=/tmp/cellproj-site
python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade \
  --target "$site" .gpupeers/whl/*.whl >>"$OUT/peers.log" 2>&1 ||
  note "cannot install pynari: no Barney rows"
md="$OUT/peers.md"
: >"$md"
for scene in ${PEER_SCENES:-wavelet32 brain wavelet66}; do
  case $scene in
    wavelet32) args=(--extent 32 --frames 10 --peer-frames 5) ;;
    wavelet66) args=(--extent 66 --frames 5 --peer-frames 3) ;;
    brain) args=(--input Data/mni152_t1_3mm.vtu --scene brain --frames 10 --peer-frames 5) ;;
    *) note "unknown scene $scene"; continue ;;
  esac
  dir=/tmp/cellproj-peers/$scene
  rm -rf "$dir" && mkdir -p "$dir"
  t=$(left 200)
  [ "$t" -lt 30 ] && { note "$scene: skipped, deadline"; continue; }
  start=$(date +%s)
  if [ -n "${BARNEY_ONLY:-}" ]; then
    python3 scripts/device/scene_transport.py unpack ".gpupeers/carry/$scene" "$dir" >>"$OUT/peers.log" 2>&1
    note "$scene: unpacked rc=$? in $(($(date +%s) - start)) s"
    echo "## $scene" >>"$md"
  else
    timeout "$t" "$rt/bin/cellproj_bench_vtk" "${args[@]}" --size 1024 --backends CUDA \
      --peers projected --export "$dir" --out "$dir/vtk.md" >>"$OUT/peers.log" 2>&1
    note "$scene: cellproj_bench_vtk rc=$? in $(($(date +%s) - start)) s"
    { echo "## $scene"; echo; cat "$dir/vtk.md" 2>/dev/null; echo; } >>"$md"
  fi
  t=$(left ${BARNEY_SECONDS:-240})
  if [ -f "$dir/scene.json" ] && [ "$t" -ge 30 ]; then
    start=$(date +%s)
    PYTHONPATH=$site PYTHONUNBUFFERED=1 timeout "$t" python3 bench/gpu/peers/barney_peer.py "$dir" \
      --limit-seconds $((t - 15)) --out "$dir/barney.md" --json "$dir/barney.json" >>"$OUT/peers.log" 2>&1
    note "$scene: barney_peer.py rc=$? in $(($(date +%s) - start)) s"
    { cat "$dir/barney.md" 2>/dev/null; echo; } >>"$md"
  fi
  (cd "$dir" && tar -cf "$OUT/peers-$scene.tar" ./*.png ./*.json ./*.md 2>/dev/null)
done
[ -n "${xvfb:-}" ] && kill "$xvfb" 2>/dev/null
note "done in $(($(date +%s) - t0)) s"
