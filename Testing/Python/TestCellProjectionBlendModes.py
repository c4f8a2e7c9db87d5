# SPDX-License-Identifier: BSD-3-Clause
"""The blend modes and shading against VTK's vtkGPUVolumeRayCastMapper.

A tetrahedralized wavelet is rendered by vtkCellProjectionMapper in each
blend mode, and the same field resampled to image data (vtkResampleToImage,
fine enough that its trilinear interpolation follows the tetrahedra's linear
one) by vtkGPUVolumeRayCastMapper with the same property, camera and blend
mode. The two agree up to the GPU mapper's sampling (a step of 0.05, or the
unit distance for additive blending, whose sum counts the samples) and the
silhouette (the image data fills its bounding box; the mesh's edge pixels are
covered exactly). Each image must also differ from the composite one, so a
mode that is ignored fails.

Shading (ShadeOn) is compared the same way, with the renderer's own light
(a headlight) and with a vtkLightKit's five lights. The GPU mapper's normals
are central differences on the image data, which (the image being much finer
than the tetrahedra) are each tetrahedron's own gradient: our
ShadingGradient Cell. Our default, Smooth, interpolates vertex gradients
instead and differs more. With more than a headlight the GPU mapper's lighting is
not the headlight's: it adds the lights' ambient colours (black by
default) instead of the volume's colour x ambient, and keeps the specular
of its last light only, with a view vector of its own; so the light kit is
compared diffuse only (Ambient and Specular 0), where the two models are
the same.

Run: PYTHONPATH=<build>/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 \
     TestCellProjectionBlendModes.py [--save DIR] [--montage PNG]
     [--shading-montage PNG]
(the montages are the README's pictures: the GPU mapper's images above, ours
below, one column a mode.)
"""
import argparse
import sys

import vtk
from cellprojection import scene
from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper

NODES = [(37, 0.2, 0.3, 1.0, 0.0), (150, 0.9, 0.9, 0.3, 0.4), (277, 1.0, 0.2, 0.1, 0.9)]
ISOVALUES = (120.0, 200.0)

# mode: (name, GPU sample distance, unit distance, largest mean difference
# in levels, largest fraction of pixels more than 10 levels apart).
# Measured on Debian 12's Mesa (llvmpipe), mean and fraction: maximum
# 0.04 and 0, minimum 0.11 and 0, average 0.03 and 0, additive 0.50 and 0,
# isosurface 0.27 and 0.007. The extremes and the average differ at the
# silhouette and by a level or two of sampling; additive is the GPU's
# sum of samples 0.5 apart against the exact integral; isosurfaces differ on
# a few grazing rays that cross a surface in one and not in the other. The
# limits leave room for other Mesa versions' rasterization.
MODES = {
    vtk.vtkVolumeMapper.MAXIMUM_INTENSITY_BLEND: ("maximum intensity", 0.05, 3.0, 0.5, 0.02),
    vtk.vtkVolumeMapper.MINIMUM_INTENSITY_BLEND: ("minimum intensity", 0.05, 3.0, 0.5, 0.02),
    vtk.vtkVolumeMapper.AVERAGE_INTENSITY_BLEND: ("average intensity", 0.05, 3.0, 0.5, 0.02),
    vtk.vtkVolumeMapper.ADDITIVE_BLEND: ("additive", 0.5, 0.5, 1.0, 0.02),
    vtk.vtkVolumeMapper.ISOSURFACE_BLEND: ("isosurface", 0.05, 3.0, 0.5, 0.02),
}
# Shaded: (name, blend mode, light kit, cell gradients, mean levels,
# fraction > 10 levels). Measured on Debian 12's Mesa (llvmpipe), mean and
# fraction: composite with cell gradients 2.36 and 0.093 (sampling and
# silhouette, as for the blend modes, and where the GPU's differences
# straddle a face); smooth 4.59 and 0.216, its isosurfaces 4.83 and 0.205
# (the smooth normals are not the field's own); the light kit, smooth, 1.52
# and 0.041. The limits leave room for other Mesa versions.
SHADED = [
    ("shaded composite, cell", vtk.vtkVolumeMapper.COMPOSITE_BLEND, False, True, 4.0, 0.15),
    ("shaded composite", vtk.vtkVolumeMapper.COMPOSITE_BLEND, False, False, 7.0, 0.3),
    ("shaded isosurface", vtk.vtkVolumeMapper.ISOSURFACE_BLEND, False, False, 7.0, 0.3),
    ("light kit diffuse", vtk.vtkVolumeMapper.COMPOSITE_BLEND, True, False, 4.0, 0.15),
]
# A mode's image against the composite one: at least this mean difference.
MIN_CHANGE = 5.0


def volume_property(unit, scale):
    ctf = vtk.vtkColorTransferFunction()
    otf = vtk.vtkPiecewiseFunction()
    for x, r, g, b, a in NODES:
        ctf.AddRGBPoint(x, r, g, b)
        otf.AddPoint(x, a * scale)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    for i, v in enumerate(ISOVALUES):
        prop.GetIsoSurfaceValues().SetValue(i, v)
    return prop


def render(mapper, data, mode, unit, size=200, shade=False, light_kit=False):
    # Additive sums over the ray: lower opacities keep it below white.
    scale = 0.1 if mode == vtk.vtkVolumeMapper.ADDITIVE_BLEND else 1.0
    mapper.SetInputData(data)
    mapper.SetBlendMode(mode)
    win, ren = scene.make_render_window((size, size))
    prop = volume_property(unit, scale)
    if shade:
        prop.ShadeOn()
        prop.SetAmbient(0.0 if light_kit else 0.2)
        prop.SetDiffuse(0.7)
        prop.SetSpecular(0.0 if light_kit else 0.3)
        prop.SetSpecularPower(15.0)
    if light_kit:
        kit = vtk.vtkLightKit()
        kit.AddLightsToRenderer(ren)
    ren.AddVolume(scene.make_volume(mapper, prop))
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(0, 0, 0)
    cam.SetPosition(20, 30, 45)
    cam.SetViewUp(0, 0, 1)
    ren.ResetCamera(-10, 10, -10, 10, -10, 10)
    win.Render()
    return scene.grab(win)


def difference(a, b, far=10):
    """Mean absolute difference (levels, over the RGB channels) and the
    fraction of pixels where a channel differs by more than `far` levels."""
    sa, sb = a.GetPointData().GetScalars(), b.GetPointData().GetScalars()
    n = sa.GetNumberOfTuples()
    total, off = 0.0, 0
    for i in range(n):
        pa, pb = sa.GetTuple3(i), sb.GetTuple3(i)
        d = [abs(x - y) for x, y in zip(pa, pb)]
        total += sum(d)
        off += max(d) > far
    return total / (3 * n), off / n


def write_montage(path, rows):
    montage = vtk.vtkImageAppend()
    montage.SetAppendAxis(1)
    for row in rows:
        row.SetAppendAxis(0)
        row.Update()
        montage.AddInputData(row.GetOutput())
    montage.Update()
    w = vtk.vtkPNGWriter()
    w.SetFileName(path)
    w.SetInputData(montage.GetOutput())
    w.Write()


def save(directory, name, img):
    w = vtk.vtkPNGWriter()
    w.SetFileName("%s/blend-%s.png" % (directory, name.replace(" ", "-")))
    w.SetInputData(img)
    w.Write()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--save", help="directory for the images")
    parser.add_argument("--montage", help="PNG of the blend modes, the GPU mapper's on top")
    parser.add_argument("--shading-montage", help="PNG of the shaded images, the same way")
    args = parser.parse_args()

    src = vtk.vtkRTAnalyticSource()
    src.SetWholeExtent(-10, 10, -10, 10, -10, 10)
    tets = vtk.vtkDataSetTriangleFilter()
    tets.SetInputConnection(src.GetOutputPort())
    tets.Update()
    resample = vtk.vtkResampleToImage()
    resample.SetInputConnection(tets.GetOutputPort())
    resample.SetSamplingDimensions(101, 101, 101)
    resample.Update()
    image = resample.GetOutput()
    image.GetPointData().SetActiveScalars("RTData")

    composite = render(vtkCellProjectionMapper(), tets.GetOutput(),
                       vtk.vtkVolumeMapper.COMPOSITE_BLEND, 3.0)
    ok = True
    rows = [vtk.vtkImageAppend(), vtk.vtkImageAppend()]  # bottom (ours), top (GPU)
    def check(name, a, b, baseline, baseline_name, allowed, far_allowed, backend, top_ok=True):
        """a against the GPU mapper's b, and against our own baseline (which
        it must differ from); the rows and files of the pictures."""
        err, far = difference(a, b)
        change = difference(a, baseline)[0]
        good = err <= allowed and far <= far_allowed and change >= MIN_CHANGE and top_ok
        print("%-22s vs vtkGPUVolumeRayCastMapper: mean %.3f levels (allowed %.1f), "
              "%.4f of the pixels > 10 levels apart (allowed %.2f); vs %s %.1f "
              "(at least %.1f); backend %s %s" %
              (name, err, allowed, far, far_allowed, baseline_name, change, MIN_CHANGE,
               backend, "ok" if good else "FAILED"))
        if args.save:
            save(args.save, name + "-cellprojection", a)
            save(args.save, name + "-gpuraycast", b)
        return good

    def gpu_mapper(step):
        gpu = vtk.vtkGPUVolumeRayCastMapper()
        gpu.AutoAdjustSampleDistancesOff()
        gpu.SetSampleDistance(step)
        return gpu

    for mode, (name, step, unit, allowed, far_allowed) in MODES.items():
        ours = vtkCellProjectionMapper()
        a = render(ours, tets.GetOutput(), mode, unit)
        b = render(gpu_mapper(step), image, mode, unit)
        top = a.GetPointData().GetScalars().GetRange(0)[1]
        ok = check(name, a, b, composite, "composite", allowed, far_allowed,
                   ours.GetLastBackendUsed(), top > 60) and ok
        rows[0].AddInputData(a)
        rows[1].AddInputData(b)
    if args.montage:
        write_montage(args.montage, rows)
    shaded_rows = [vtk.vtkImageAppend(), vtk.vtkImageAppend()]
    for name, mode, kit, cell, allowed, far_allowed in SHADED:
        ours = vtkCellProjectionMapper()
        if cell:
            ours.SetShadingGradientToCell()
        a = render(ours, tets.GetOutput(), mode, 3.0, shade=True, light_kit=kit)
        b = render(gpu_mapper(0.05), image, mode, 3.0, shade=True, light_kit=kit)
        unshaded = render(vtkCellProjectionMapper(), tets.GetOutput(), mode, 3.0, light_kit=kit)
        ok = check(name, a, b, unshaded, "unshaded", allowed, far_allowed,
                   ours.GetLastBackendUsed()) and ok
        shaded_rows[0].AddInputData(a)
        shaded_rows[1].AddInputData(b)
    if args.shading_montage:
        write_montage(args.shading_montage, shaded_rows)
    print("PASSED" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
