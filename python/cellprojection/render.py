# SPDX-License-Identifier: BSD-3-Clause
"""Volume render an unstructured grid to a PNG with vtkCellProjectionMapper.

Run with no arguments to render the bundled MNI152 brain
(Data/mni152_t1_3mm.vtu). Use --mapper raycast|projected|zsweep to render the
same scene with VTK's own unstructured-grid volume mappers for comparison.

Needs an X display for the OpenGL context; headless, use
    xvfb-run -a cellproj-render [options]

Defaults (--scene generic): colour map "Cool to Warm"; opacity a linear
ramp from 0 at the scalar minimum to 1 at the maximum; camera VTK's default
view (looking down -z, +y up) turned by --elevation (about the horizontal
screen axis), then --azimuth (about the new view-up), then --roll. Always:
scalar-opacity unit distance 1/100 of the mesh's bounding-box diagonal (an
opacity-1 region that thick absorbs 63% of the light).
--scene brain (the default when no input is given) is tuned for the
bundled brain: grey-scale cortex seen from the front left (values below).
Options given on the command line override the scene's values.
"""

import argparse
import math
import sys
from pathlib import Path

import vtk

from cellprojection import scene


# The largest framebuffer side common OpenGL implementations offer (Mesa's
# llvmpipe and most GPUs): a window beyond it cannot be drawn.
MAX_SIDE = 16384


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, got '{text}'") from None
    if not (0 < w <= MAX_SIDE and 0 < h <= MAX_SIDE):
        raise argparse.ArgumentTypeError(
            f"width and height must be 1 to {MAX_SIDE} pixels, got '{text}'")
    return w, h


def _positive(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got '{text}'")
    return v


def _numbers(text):
    """The comma-separated numbers of text (empty when one is not a number)."""
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        return ()


def _rgb(text):
    rgb = _numbers(text)
    if len(rgb) != 3:
        raise argparse.ArgumentTypeError(f"expected r,g,b in 0..1, got '{text}'")
    return rgb


def _plane(text):
    values = _numbers(text)
    if len(values) != 4 or not all(math.isfinite(v) for v in values) or \
            not any(values[:3]):
        raise argparse.ArgumentTypeError(
            f"expected nx,ny,nz,d with a non-zero normal, got '{text}'")
    return values


# --blend names and vtkVolumeMapper's blend-mode values.
BLENDS = {"composite": 0, "mip": 1, "minip": 2, "average": 3, "additive": 4, "iso": 5}


def _blend(text):
    """(mode name, isovalues) from 'mip', ..., or 'iso:V[,V...]'."""
    name, _, values = text.partition(":")
    if name not in BLENDS:
        raise argparse.ArgumentTypeError(
            f"expected one of {', '.join(BLENDS)} (iso as iso:V[,V...]), got '{text}'")
    iso = _numbers(values) if values else ()
    if name == "iso" and (not iso or not all(math.isfinite(v) for v in iso)):
        raise argparse.ArgumentTypeError(f"expected iso:V[,V...] with finite values, got '{text}'")
    if name != "iso" and values:
        raise argparse.ArgumentTypeError(f"only iso takes values, got '{text}'")
    return name, iso


def build_parser():
    scenes = "\n".join(f"  --scene {name}: {values}" for name, values in scene.SCENES.items())
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                epilog=__doc__.split("\n\n", 1)[1] + "\n" + scenes,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", nargs="?", type=Path, default=None,
                   help=f"mesh file (.vtu .pvtu .vtk .vti .vts .vtr .vtm .ex2 .exo); "
                        f"default the bundled brain, {scene.DEFAULT_DATA.name}")
    g = p.add_argument_group("data and transfer functions")
    g.add_argument("--array", help="scalar array name (default: active point scalars, "
                                   "else first numeric point array, else cell array)")
    g.add_argument("--cell", action="store_true", help="use cell data")
    g.add_argument("--colormap", help="ParaView preset name or JSON preset file "
                                      "(see --list-colormaps)")
    g.add_argument("--opacity", help="'s0:a0,s1:a1,...' in data units, or a JSON file "
                                     "([[s,a],...], [s,a,...] or ParaView {'Points':...})")
    g.add_argument("--unit-distance", type=_positive,
                   help="ScalarOpacityUnitDistance (default: diagonal / 100)")
    g.add_argument("--list-colormaps", action="store_true", help="print presets and exit")
    g = p.add_argument_group("view")
    g.add_argument("--size", type=_size, default=(800, 800), help="WxH (default 800x800)")
    g.add_argument("--scene", choices=("auto",) + tuple(scene.SCENES), default="auto",
                   help="defaults for colour map, opacity and camera (default auto: "
                        "brain when no input is given, else generic)")
    g.add_argument("--azimuth", type=float, help="degrees (default: from --scene)")
    g.add_argument("--elevation", type=float, help="degrees (default: from --scene)")
    g.add_argument("--roll", type=float, default=0.0, help="degrees (default 0)")
    g.add_argument("--zoom", type=_positive, help="zoom factor (default: from --scene)")
    g.add_argument("--parallel", action="store_true", help="parallel projection")
    g.add_argument("--background", type=_rgb, default=(0.0, 0.0, 0.0),
                   help="r,g,b in 0..1 (default 0,0,0)")
    g.add_argument("--clip", type=_plane, action="append", default=[], metavar="NX,NY,NZ,D",
                   help="clipping plane keeping the points x with n.x >= d (world "
                        "coordinates; repeatable, up to 6; VTK's own unstructured "
                        "mappers ignore them)")
    g = p.add_argument_group("mapper")
    g.add_argument("--mapper", choices=scene.MAPPERS, default="cellprojection")
    g.add_argument("--backend", choices=scene.BACKENDS, default="auto",
                   help="cellprojection backend (default auto)")
    g.add_argument("--blend", type=_blend, default=("composite", ()),
                   metavar="{" + ",".join(BLENDS) + ":V[,V...]}",
                   help="blend mode (cellprojection; default composite): maximum or "
                        "minimum intensity, average, additive, or isosurfaces at the "
                        "values V")
    g.add_argument("--shade", nargs="?", const="headlight", choices=("headlight", "kit"),
                   help="light composite and isosurface blending (cellprojection): with "
                        "the renderer's headlight (default) or a vtkLightKit, and VTK's "
                        "default ambient 0.1, diffuse 0.7, specular 0.2, power 10")
    g.add_argument("--gradient", choices=("smooth", "cell"), default="smooth",
                   help="--shade's normals: smooth vertex gradients (default) or each "
                        "tetrahedron's own, exact but faceted")
    g.add_argument("--integration", choices=scene.INTEGRATIONS, default="exact",
                   help="cellprojection ray integration (default exact)")
    g.add_argument("--samples", type=int, help="samples per cell for --integration sampled")
    g.add_argument("--threads", type=int, help="CPU threads (cellprojection, raycast)")
    g = p.add_argument_group("output")
    g.add_argument("-o", "--output", type=Path, default=Path("cellprojection.png"),
                   help="PNG file (default cellprojection.png)")
    g.add_argument("--time", action="store_true", help="print the render time")
    g.add_argument("--frames", type=int, default=1,
                   help="render this many frames (first one includes setup); with --time")
    return p


def apply_scene_defaults(args):
    """Fill in the input and the options left unset from the chosen scene."""
    if args.scene == "auto":
        args.scene = "brain" if args.input is None else "generic"
    args.input = args.input or scene.DEFAULT_DATA
    for key, value in scene.SCENES[args.scene].items():
        if getattr(args, key) is None:
            setattr(args, key, value)


def build_scene(args):
    """Load the data, set up mapper, property and camera; return the window."""
    grid = scene.load_grid(args.input)
    scalars = scene.pick_scalars(grid, args.array, args.cell)
    unit = args.unit_distance or scene.default_unit_distance(grid)
    prop = scene.make_property(scene.load_colormap(args.colormap),
                               scene.parse_opacity(args.opacity, scalars.range),
                               scalars.range, unit)
    mapper = scene.make_mapper(args.mapper, scalars, args.backend, args.integration,
                               args.samples, args.threads)
    mapper.SetInputData(grid)
    blend, isovalues = args.blend
    if blend != "composite":
        if args.mapper != "cellprojection":
            raise scene.SceneError(f"--blend {blend} needs --mapper cellprojection "
                                   f"({args.mapper} composites only)")
        mapper.SetBlendMode(BLENDS[blend])
    if args.shade:
        if args.mapper != "cellprojection":
            raise scene.SceneError(f"--shade needs --mapper cellprojection "
                                   f"({args.mapper} does not shade)")
        if blend not in ("composite", "iso"):
            print(f"warning: --blend {blend} is not shaded (VTK shades composite and "
                  f"isosurface blending only)", file=sys.stderr)
        prop.ShadeOn()
        if args.gradient == "cell":
            mapper.SetShadingGradientToCell()

    for i, v in enumerate(isovalues):
        prop.GetIsoSurfaceValues().SetValue(i, v)
        if not scalars.range[0] <= v <= scalars.range[1]:
            print(f"warning: isovalue {v:g} lies outside the data range "
                  f"[{scalars.range[0]:g}, {scalars.range[1]:g}] and draws nothing",
                  file=sys.stderr)
    for plane in args.clip:
        mapper.AddClippingPlane(scene.make_plane(*plane))
    window, renderer = scene.make_render_window(args.size, args.background)
    if args.shade == "kit":
        vtk.vtkLightKit().AddLightsToRenderer(renderer)
    renderer.AddVolume(scene.make_volume(mapper, prop))
    scene.setup_camera(renderer, args.azimuth, args.elevation, args.roll, args.zoom,
                       args.parallel)
    print(f"{args.input}: {grid.GetNumberOfPoints()} points, {grid.GetNumberOfCells()} "
          f"tetrahedra; {scalars.association} array '{scalars.name}' range "
          f"[{scalars.range[0]:g}, {scalars.range[1]:g}]; unit distance {unit:g}; "
          f"mapper {args.mapper}, blend {blend}"
          f"{', shaded (' + args.shade + ')' if args.shade else ''}, scene {args.scene}")
    return window


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.list_colormaps:
        print("\n".join(scene.preset_names()))
        return 0
    apply_scene_defaults(args)
    try:
        scene.check_writable(args.output)
        window = build_scene(args)
        with scene.ErrorCollector(window) as errors:
            times = scene.render_frames(window, args.frames)
        errors.raise_first("rendering failed")
        scene.check_drawn(window)
        scene.save_png(window, args.output)
    except scene.SceneError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if args.time:
        for i, t in enumerate(times):
            print(f"render time frame {i}: {t:.4f} s")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
