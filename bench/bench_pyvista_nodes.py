# SPDX-License-Identifier: BSD-3-Clause
"""What PyVista's dense transfer functions cost: the same scene through
cellprojection.pyvista.add_volume with a 256-node colour map (what PyVista
makes of "viridis" and every named map) and with 3- and 8-node ones, rendered in
turn (A B A B ...) in one process, rotated frames, the engine's own time
(LastEngineTime). Prints a Markdown table with the ratio; --out writes it.

  xvfb-run -a python3 bench/bench_pyvista_nodes.py [--extent 16] [--size 512]
      [--frames 4] [--rounds 3] [--out bench/results/DATE-pyvista-nodes.md]

Needs PyVista and the cellprojection package (PYTHONPATH=build/lib/python3/dist-packages).
"""
import argparse
import platform
import statistics
import sys
from datetime import date
from pathlib import Path

import pyvista as pv
import vtk

from cellprojection import pyvista as cpv


def scene(extent, size, cmap, n_colors, backend):
    grid = pv.Wavelet(extent=(-extent, extent) * 3).cast_to_unstructured_grid().triangulate()
    pl = pv.Plotter(off_screen=True, window_size=(size, size))
    actor = cpv.add_volume(pl, grid, scalars="RTData", cmap=cmap, n_colors=n_colors,
                           opacity="linear", opacity_unit_distance=2.0, backend=backend,
                           show_scalar_bar=False)
    pl.camera_position = "xy"
    pl.camera.azimuth = 30
    pl.camera.elevation = 20
    pl.reset_camera()
    pl.screenshot(return_img=True)  # the first frame: mesh upload, set-up
    return pl, actor


def frames(pl, actor, count):
    times = []
    for _ in range(count):
        pl.camera.azimuth += 5
        pl.render()
        times.append(actor.GetMapper().GetLastEngineTime())
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--extent", type=int, default=16)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--frames", type=int, default=4)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--backend", default="openmp")
    p.add_argument("--out", type=Path)
    args = p.parse_args()
    eight = ["navy", "blue", "cyan", "green", "yellow", "orange", "red", "darkred"]
    cases = {"3 nodes": (["blue", "white", "red"], 3), "8 nodes": (eight, 8),
             "256 nodes": ("viridis", 256)}
    plots = {name: scene(args.extent, args.size, cmap, n, args.backend)
             for name, (cmap, n) in cases.items()}
    best = {name: float("inf") for name in cases}
    for _ in range(args.rounds):
        for name, (pl, actor) in plots.items():
            best[name] = min(best[name], frames(pl, actor, args.frames))
    nodes = {name: actor.GetProperty().GetRGBTransferFunction(0).GetSize()
             for name, (pl, actor) in plots.items()}
    records = plots["3 nodes"][1].GetMapper().GetNumberOfIntersectionRecords()
    tets = plots["3 nodes"][1].GetMapper().GetNumberOfTetrahedra()
    lines = [
        f"# PyVista's 256-node transfer functions ({date.today()})",
        "",
        f"`{' '.join(sys.argv)}`: wavelet ±{args.extent} ({tets} tetrahedra, {records} records), "
        f"{args.size}², backend {args.backend}, VTK {vtk.vtkVersion.GetVTKVersion()}, "
        f"PyVista {pv.__version__}, {platform.node()}; median engine time of "
        f"{args.frames} rotated frames, fastest of {args.rounds} interleaved rounds.",
        "",
        "| colour map | nodes (colour) | engine (s) | / 3 nodes | / 8 nodes |",
        "|---|---:|---:|---:|---:|",
    ]
    for name in cases:
        lines.append(f"| {name} | {nodes[name]} | {best[name]:.3f} | "
                     f"{best[name] / best['3 nodes']:.2f} | {best[name] / best['8 nodes']:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
