# SPDX-License-Identifier: BSD-3-Clause
"""cellprojection.pyvista.add_volume against PyVista's own Plotter.add_volume.

1. The same picture as PyVista's add_volume (whose UnstructuredGrid mapper
   is vtkUnstructuredGridVolumeRayCastMapper) on a scene where that mapper is
   right: a tetrahedralized wavelet seen at an angle (no ray grazes shared
   faces there), PyVista's "viridis" and "sigmoid". Compared as VTK's
   regression tests compare, vtkImageDifference's thresholded error, below
   10: the threshold of the C++ Wavelet regression test, for the same reason
   (the ray-cast mapper tabulates its integral; ours is exact).
2. The scalar bar is there, titled with the array's name.
3. Grids that are not all tetrahedra (hexahedra of an ImageData, as PyVista
   users pass them), cell data, named opacities and a LookupTable render.
4. The mapper is vtkCellProjectionMapper, on the backend asked for.
5. A 256-node map (what PyVista makes of every colour map) against a 3-node
   one: the frame times are printed (the README quotes them).

Exits 77 (skipped) where PyVista is not installed (Debian 12).
"""
import sys
import time

try:
    import pyvista as pv
except ImportError:
    print("SKIPPED: PyVista is not installed (python3-pyvista is in Debian 13 and sid)")
    sys.exit(77)
import numpy as np
import vtk
from vtk.util import numpy_support

from cellprojection import pyvista as cpv

SIZE = (300, 300)
THRESHOLD = 10.0


def wavelet():
    return pv.Wavelet(extent=(-10, 10, -10, 10, -10, 10)).cast_to_unstructured_grid().triangulate()


def plotter():
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.background_color = "black"
    return pl


def view(pl):
    pl.camera_position = "xy"
    pl.camera.azimuth = 35
    pl.camera.elevation = 25
    pl.reset_camera()


def screenshot(pl):
    """The plotter's frame as vtkImageData (PyVista renders it first)."""
    rgb = np.flipud(pl.screenshot(return_img=True, transparent_background=False))[..., :3]
    image = vtk.vtkImageData()
    image.SetDimensions(rgb.shape[1], rgb.shape[0], 1)
    image.GetPointData().SetScalars(
        numpy_support.numpy_to_vtk(np.ascontiguousarray(rgb).reshape(-1, 3), deep=True))
    return image


def thresholded_error(a, b):
    diff = vtk.vtkImageDifference()
    diff.SetInputData(a)
    diff.SetImageData(b)
    diff.Update()
    return diff.GetThresholdedError()


def lit(image):
    rgb = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars())
    return int((rgb[:, :3].max(axis=1) > 0).sum())


def main():
    ok = True
    kwargs = dict(scalars="RTData", cmap="viridis", opacity="sigmoid", opacity_unit_distance=2.0)

    theirs = plotter()
    theirs.add_volume(wavelet(), **kwargs)
    view(theirs)
    reference = screenshot(theirs)

    ours = plotter()
    actor = cpv.add_volume(ours, wavelet(), backend="openmp", **kwargs)
    view(ours)
    image = screenshot(ours)
    mapper = actor.GetMapper()
    error = thresholded_error(image, reference)
    print(f"same scene as Plotter.add_volume: thresholded error {error:.2f} (< {THRESHOLD}); "
          f"lit pixels {lit(image)} vs {lit(reference)}")
    ok &= error < THRESHOLD and lit(image) > 1000
    # The comparison can fail: another colour map is far above the threshold.
    other = plotter()
    cpv.add_volume(other, wavelet(), backend="openmp", **dict(kwargs, cmap="coolwarm"))
    view(other)
    wrong = thresholded_error(screenshot(other), reference)
    print(f"control, 'coolwarm' against 'viridis': thresholded error {wrong:.2f} (> {THRESHOLD})")
    ok &= wrong > THRESHOLD
    print(f"mapper {mapper.GetClassName()}, backend used {mapper.GetLastBackendUsed()}")
    ok &= mapper.GetClassName() == "vtkCellProjectionMapper"
    ok &= mapper.GetLastBackendUsed() == "OpenMP"

    bars = list(ours.scalar_bars.keys())
    print(f"scalar bars: {bars}")
    ok &= bars == ["RTData"]

    # Not all tetrahedra: the ImageData's hexahedra, and cell data.
    hexes = pv.Wavelet(extent=(-6, 6, -6, 6, -6, 6))
    hexes.cell_data["c"] = np.arange(hexes.n_cells, dtype=float)
    for name, mesh, extra in (
            ("hexahedra, point data", hexes, dict(scalars="RTData", opacity="linear")),
            ("hexahedra, cell data", hexes, dict(scalars="c", opacity="geom")),
            ("LookupTable", wavelet(), dict(scalars="RTData", cmap=pv.LookupTable("coolwarm"),
                                            opacity="linear_r"))):
        pl = plotter()
        cpv.add_volume(pl, mesh, backend="openmp", opacity_unit_distance=2.0, **extra)
        view(pl)
        n = lit(screenshot(pl))
        print(f"{name}: {n} lit pixels")
        ok &= n > 1000

    # Dense maps: PyVista's 256-node tables against 3 nodes.
    for cmap in ("viridis", ["blue", "white", "red"]):
        pl = plotter()
        a = cpv.add_volume(pl, wavelet(), scalars="RTData", cmap=cmap, opacity="linear",
                           opacity_unit_distance=2.0, backend="openmp", n_colors=256 if
                           isinstance(cmap, str) else 3)
        view(pl)
        screenshot(pl)
        times = []
        for _ in range(3):
            pl.camera.azimuth += 5
            start = time.perf_counter()
            pl.render()
            times.append(time.perf_counter() - start)
        nodes = a.GetProperty().GetRGBTransferFunction(0).GetSize()
        print(f"{nodes}-node colour map: frame {min(times) * 1e3:.1f} ms, engine "
              f"{a.GetMapper().GetLastEngineTime() * 1e3:.1f} ms")

    print("PASSED" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
