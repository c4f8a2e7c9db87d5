#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Run here (Debian 12, after scripts/build.sh with CUDA): packs what the VTK
# regression tests need on the GPU machine, which has no VTK and no X server:
# the test program, the VTK-level benchmark and the mapper library from build/, Debian's VTK and its
# dependencies, Xvfb with xkbcomp and the keyboard data, and Mesa's software
# GL (the tests draw their windows through it; the volume itself is computed
# by the CUDA backend). Two archives, because together they exceed what one
# device call carries (64 MiB):
#   .gpuvtk/a.tar.xz  the largest libraries (LLVM and what it needs)
#   .gpuvtk/b.tar.xz  everything else
# Then: call 1 carries .gpuvtk/a.tar.xz (run_gpu_tests.sh unpacks it into
# /tmp/cellproj-rt when VTK_PART=a), call 2, while the machine is still
# warm, carries .gpuvtk/b.tar.xz and runs scripts/device/run_vtk_tests.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${BUILD_DIR:-build}
exe="$build/bin/vtkCellProjectionMapperCxxTests"
bench="$build/bin/cellproj_bench_vtk"
[ -x "$exe" ] || { echo "no $exe: run scripts/build.sh first" >&2; exit 1; }
grep -q 'CELLPROJ_ENABLE_CUDA:BOOL=ON' "$build/CMakeCache.txt" ||
  { echo "$build was configured without CUDA" >&2; exit 1; }
dri=/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so
glx=/usr/lib/x86_64-linux-gnu/libGLX_mesa.so.0
for f in "$dri" "$glx" /usr/bin/Xvfb /usr/bin/xkbcomp; do
  [ -e "$f" ] || { echo "missing $f (apt-get install xvfb libgl1-mesa-dri x11-xkb-utils)" >&2; exit 1; }
done

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/rt/lib" "$stage/rt/bin" "$stage/rt/dri" "$stage/big/lib"
# The C library, the C++ runtime and the loader are the GPU machine's own
# (newer, backward compatible); everything else comes from here.
system='^(libc|libm|libpthread|libdl|librt|libstdc\+\+|libgcc_s|ld-linux-x86-64)\.so'
big='^(libLLVM|libz3|libicudata|libicuuc|libicui18n)'
for f in "$exe" "$bench" "$build"/lib/libvtkCellProjectionMapper.so* "$dri" "$glx" /usr/bin/Xvfb /usr/bin/xkbcomp; do
  ldd "$f" | awk '/=> \// {print $3}'
done | sort -u | while read -r lib; do
  name=$(basename "$lib")
  [[ $name =~ $system ]] && continue
  if [[ $name =~ $big ]]; then cp -L "$lib" "$stage/big/lib/"; else cp -L "$lib" "$stage/rt/lib/"; fi
done
cp -L "$build"/lib/libvtkCellProjectionMapper.so* "$glx" "$stage/rt/lib/"
cp -L "$exe" "$bench" /usr/bin/Xvfb /usr/bin/xkbcomp "$stage/rt/bin/"
cp -L "$dri" "$stage/rt/dri/"
cp -r /usr/share/X11/xkb "$stage/rt/xkb"
mkdir -p .gpuvtk
XZ_OPT="-6 -T0" tar -C "$stage/big" -cJf .gpuvtk/a.tar.xz .
XZ_OPT="-6 -T0" tar -C "$stage/rt" -cJf .gpuvtk/b.tar.xz .
du -h .gpuvtk/*.tar.xz
