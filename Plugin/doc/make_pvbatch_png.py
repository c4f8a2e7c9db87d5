# SPDX-License-Identifier: BSD-3-Clause
"""Regenerates Plugin/doc/pvbatch.png from the ParaView tests' images:
maximum intensity, composite unshaded, composite shaded (Shade 1, smooth
normals, a headlight), shaded isosurfaces; all Cell Projection Volume.

Run after `ctest -L paraview` in build-pv, with Debian's Python (VTK):
    /usr/bin/python3 Plugin/doc/make_pvbatch_png.py build-pv/Testing/ParaView/images
"""
import os
import sys

import vtk

IMAGES = ["cp_blend_Maximum_Intensity", "cp_shade_composite_off", "cp_shade_composite_on",
          "cp_shade_isosurface_on"]


def main():
    folder = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__),
                                                             "pvbatch.png")
    row = vtk.vtkImageAppend()
    row.SetAppendAxis(0)
    for name in IMAGES:
        reader = vtk.vtkPNGReader()
        reader.SetFileName(os.path.join(folder, name + ".png"))
        reader.Update()
        row.AddInputData(reader.GetOutput())
    row.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputData(row.GetOutput())
    writer.Write()
    print("wrote", out)


if __name__ == "__main__":
    main()
