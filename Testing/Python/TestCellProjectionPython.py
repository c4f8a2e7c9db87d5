# SPDX-License-Identifier: BSD-3-Clause
"""Imports the wrapped vtkCellProjectionMapper with Debian's Python, renders a
tetrahedralized wavelet with it and with vtkUnstructuredGridVolumeRayCastMapper
in the same window set-up, and compares the two with VTK's image difference.

Run: PYTHONPATH=<build>/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 \
     TestCellProjectionPython.py [--save DIR]
"""
import argparse
import sys

import vtk
from cellprojection import scene
from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper

# Opacity nodes only at colour nodes: the ray-cast mapper's integrator ignores
# the others (doc/vtk-peer-mappers.md).
NODES = [(37, 0.23, 0.30, 0.75, 0.0), (110, 0.35, 0.70, 0.90, 0.03),
         (160, 0.95, 0.90, 0.45, 0.08), (210, 0.90, 0.45, 0.20, 0.15),
         (277, 0.70, 0.02, 0.15, 0.35)]
# Mean per-pixel error (vtkImageDifference's thresholded error) allowed.
MAX_ERROR = 2.0


def render(mapper, size=200):
    src = vtk.vtkRTAnalyticSource()
    src.SetWholeExtent(-8, 8, -8, 8, -8, 8)
    tet = vtk.vtkDataSetTriangleFilter()
    tet.SetInputConnection(src.GetOutputPort())
    mapper.SetInputConnection(tet.GetOutputPort())
    ctf = vtk.vtkColorTransferFunction()
    otf = vtk.vtkPiecewiseFunction()
    for x, r, g, b, a in NODES:
        ctf.AddRGBPoint(x, r, g, b)
        otf.AddPoint(x, a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    win, ren = scene.make_render_window((size, size))
    ren.AddVolume(scene.make_volume(mapper, prop))
    ren.ResetCamera()
    ren.GetActiveCamera().Azimuth(30)
    ren.GetActiveCamera().Elevation(20)
    ren.ResetCameraClippingRange()
    win.Render()
    return scene.grab(win)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--save", help="directory for the two images")
    args = parser.parse_args()

    ours = vtkCellProjectionMapper()
    assert ours.IsA("vtkUnstructuredGridVolumeMapper")
    ours.SetBackend(vtkCellProjectionMapper.BACKEND_AUTO)
    a = render(ours)
    print("backend", ours.GetLastBackendUsed(), "records", ours.GetNumberOfIntersectionRecords())

    rc = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    rc.SetRayIntegrator(vtk.vtkUnstructuredGridLinearRayIntegrator())
    rc.AutoAdjustSampleDistancesOff()
    b = render(rc)

    rng = a.GetPointData().GetScalars().GetRange(0)
    assert rng[1] > 60, "nothing rendered: %s" % (rng,)
    diff = vtk.vtkImageDifference()
    diff.SetInputData(a)
    diff.SetImageData(b)
    diff.Update()
    err = diff.GetThresholdedError()
    print("thresholded error vs ray-cast:", err, "allowed", MAX_ERROR)
    if args.save:
        for name, img in (("cellprojection", a), ("raycast", b)):
            w = vtk.vtkPNGWriter()
            w.SetFileName("%s/python-%s.png" % (args.save, name))
            w.SetInputData(img)
            w.Write()
    if err > MAX_ERROR:
        print("FAILED")
        return 1
    print("PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main())
