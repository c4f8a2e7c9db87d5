#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Regenerates Plugin/doc/gui.png: the ParaView GUI showing the
# "Cell Projection Volume" representation, its Properties group and the
# colour map editor. Needs xvfb, xdotool and imagemagick (import):
#
#   xvfb-run -a -s "-screen 0 1400x900x24" Plugin/doc/make_gui_png.sh \
#       <dir holding CellProjection.so> [out.png]
#
# Clicks are placed for a 1400x900 screen and ParaView 5.11's default layout.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
plugin_dir="$(cd "$1" && pwd)"
out="${2:-$here/gui.png}"

cfg="$(mktemp -d)"
mkdir -p "$cfg/ParaView"
printf '[General]\nGeneralSettings.ShowWelcomeDialog=0\n' > "$cfg/ParaView/ParaView5.11.0.ini"

XDG_CONFIG_HOME="$cfg" PV_PLUGIN_PATH="$plugin_dir" \
  paraview -qwindowgeometry 1400x900+0+0 --script="$here/gui_scene.py" &
pv=$!
trap 'kill "$pv" 2>/dev/null || true; rm -rf "$cfg"' EXIT
sleep 25
xdotool mousemove 48 693 click 1          # Coloring > Edit: colour map editor
sleep 3
xdotool mousemove 130 760                 # Properties: to the bottom, then up to "Cell Projection"
for _ in $(seq 20); do xdotool click 5; sleep 0.1; done
for _ in 1 2 3 4; do xdotool click 4; sleep 0.2; done
sleep 2
import -window root "$out"
echo "wrote $out"
