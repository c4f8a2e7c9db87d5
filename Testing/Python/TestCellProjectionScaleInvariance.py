# SPDX-License-Identifier: BSD-3-Clause
"""The bundled brain scaled by 1e-6 to 1e6 and moved by up to 1e7 (a
vtkTransformFilter in double precision, as a user would), rendered with the
CLI's brain scene: the camera and the unit distance follow the data, so every
window must match the unscaled one. Before the depth map and the mesh origin,
the x1000 brain lit 1583 of 42104 pixels and a 1e7 offset made tetrahedra
"degenerate".

Run: PYTHONPATH=<build>/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 \
     TestCellProjectionScaleInvariance.py [--backend openmp] [--save DIR]
"""
import argparse
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy

from cellprojection import scene

# (scale, shift): millimetres to kilometres, UTM, geocentric offsets.
PLACEMENTS = [(1e-6, (0, 0, 0)), (10.0, (0, 0, 0)), (100.0, (0, 0, 0)), (1e3, (0, 0, 0)),
              (1e6, (0, 0, 0)), (1.0, (1e7, 1e7, 1e7)), (1e3, (5e5, 4e6, 0)),
              (1e-3, (6.4e6, 0, 0))]
SIZE = 200
# Window bytes: float rounding of the transformed positions (6e-8 of the
# mesh) changes an opacity by far less than one step of 1/255; two steps
# allow for a pixel whose colour lies at a rounding boundary. Lit pixels:
# the silhouette may move by a pixel where a tetrahedron's edge passes
# within float noise of a pixel centre.
MAX_BYTE_DIFF = 2
MAX_LIT_CHANGE = 0.002


def render(grid, backend):
    window, _, mapper, _ = scene.scene_window(grid, scene.BRAIN_SCENE, backend, (SIZE, SIZE))
    window.Render()
    image = scene.grab(window)
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).astype(int)
    return image, pixels, mapper


def transformed(grid, scale, shift):
    t = vtk.vtkTransform()
    t.Translate(*shift)
    t.Scale(scale, scale, scale)
    f = vtk.vtkTransformFilter()
    f.SetTransform(t)
    f.SetOutputPointsPrecision(vtk.vtkAlgorithm.DOUBLE_PRECISION)
    f.SetInputData(grid)
    f.Update()
    out = vtk.vtkUnstructuredGrid()
    out.DeepCopy(f.GetOutput())
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--backend", default="openmp", choices=scene.BACKENDS)
    parser.add_argument("--save", help="directory for the images")
    args = parser.parse_args()

    grid = scene.load_grid(scene.DEFAULT_DATA)
    base, base_pixels, mapper = render(grid, args.backend)
    lit = int((base_pixels.max(axis=1) > 0).sum())
    print(f"scale 1: {lit} lit pixels, mean {base_pixels.mean():.2f}, "
          f"backend {mapper.GetLastBackendUsed()}")
    assert lit > 0.3 * SIZE * SIZE, "the unscaled brain should fill much of the view"
    failed = []
    for scale, shift in PLACEMENTS:
        image, pixels, mapper = render(transformed(grid, scale, shift), args.backend)
        n = int((pixels.max(axis=1) > 0).sum())
        diff = int(abs(pixels - base_pixels).max())
        print(f"scale {scale:g} shift {shift}: {n} lit pixels, mean {pixels.mean():.2f}, "
              f"max byte diff {diff}, records {mapper.GetNumberOfIntersectionRecords()}")
        if args.save:
            w = vtk.vtkPNGWriter()
            w.SetFileName(f"{args.save}/scale-{scale:g}-{shift[0]:g}.png")
            w.SetInputData(image)
            w.Write()
        if diff > MAX_BYTE_DIFF or abs(n - lit) > MAX_LIT_CHANGE * lit:
            failed.append((scale, shift))
    if failed:
        print("FAILED:", failed)
        return 1
    print("PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main())
