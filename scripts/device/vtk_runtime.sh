# SPDX-License-Identifier: BSD-3-Clause
# Sourced by the device scripts that run VTK programs on the GPU machine
# (run_vtk_tests.sh, run_gpu_peers.sh), from the repository root there. It
# unpacks part b of the runtime that scripts/device/prepare_vtk.sh packs here
# (when this call carries .gpuvtk/b.tar.xz), checks that part a came in an
# earlier call on the same machine, and starts the carried Xvfb on :77.
# Sets rt, xvfb (its pid) and DISPLAY; returns 1 or 2 when the runtime is not
# there, with the reason in $summary.
rt=/tmp/cellproj-rt
mkdir -p "$rt"
if [ -f .gpuvtk/b.tar.xz ]; then
  tar -C "$rt" -xJf .gpuvtk/b.tar.xz || { echo "cannot unpack part b" | tee -a "$summary"; return 1; }
fi
if ! ls "$rt"/lib/libLLVM* >/dev/null 2>&1 || [ ! -x "$rt/bin/vtkCellProjectionMapperCxxTests" ]; then
  echo "runtime incomplete in $rt (part a: $(ls "$rt"/lib/libLLVM* 2>/dev/null | wc -l) LLVM, part b: $(ls "$rt"/bin 2>/dev/null | wc -l) programs); the machine may have been replaced since part a came" | tee -a "$summary"
  return 2
fi
export LD_LIBRARY_PATH="$rt/lib"
export LIBGL_DRIVERS_PATH="$rt/dri"
# Xvfb's GLX loads its software renderer from its compiled-in directory and
# runs xkbcomp from /usr/bin: put them there only where the image has none.
mkdir -p /usr/lib/x86_64-linux-gnu/dri
[ -e /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so ] || cp "$rt/dri/swrast_dri.so" /usr/lib/x86_64-linux-gnu/dri/
[ -e /usr/bin/xkbcomp ] || cp "$rt/bin/xkbcomp" /usr/bin/
"$rt/bin/Xvfb" :77 -screen 0 1280x1024x24 -nolisten tcp -noreset -xkbdir "$rt/xkb" >"$OUT/xvfb.log" 2>&1 &
xvfb=$!
for _ in $(seq 50); do [ -e /tmp/.X11-unix/X77 ] && break; sleep 0.1; done
export DISPLAY=:77
# nvidia_glx: the directory of NVIDIA's GLX vendor library, empty where the
# machine has none. With it on LD_LIBRARY_PATH and
# __GLX_VENDOR_LIBRARY_NAME=nvidia a window draws with the card's OpenGL.
nvidia_glx=$(ldconfig -p | awk '/libGLX_nvidia.so.0/ {print $NF; exit}')
[ -n "$nvidia_glx" ] && nvidia_glx=$(dirname "$nvidia_glx")
return 0
