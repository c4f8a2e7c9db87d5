# SPDX-License-Identifier: BSD-3-Clause
"""Shared scene, transfer functions and image comparison for the pvbatch tests
of the CellProjection plugin (and for make_baselines.py).

Scripts run as  pvbatch SCRIPT --plugin PATH --baselines DIR --output DIR
[--threshold T]; under mpiexec with --symmetric every rank runs the script.
"""
import argparse
import os
import sys

from paraview import servermanager
from paraview.simple import (Calculator, ColorBy, GetColorTransferFunction,
                             GetOpacityTransferFunction, Hide, Render,
                             ResampleToImage, SaveScreenshot, Show, Tetrahedralize,
                             Wavelet, CreateRenderView, LoadPlugin)

REP_TYPE = "Cell Projection Volume"
SIZE = [320, 320]

# Transfer functions: (array, [(scalar, r, g, b, opacity), ...]). Opacity
# nodes sit at the colour nodes: VTK's ray-cast integrator (the baseline)
# only splits ray segments at colour nodes.
STATES = {
    "rtdata": ("RTData", [(37.0, 0.23, 0.30, 0.75, 0.00),
                          (120.0, 0.40, 0.80, 0.90, 0.05),
                          (190.0, 0.95, 0.85, 0.30, 0.25),
                          (277.0, 0.80, 0.10, 0.10, 0.80)]),
    "rtdata_warm": ("RTData", [(37.0, 0.10, 0.05, 0.00, 0.00),
                               (140.0, 0.90, 0.30, 0.05, 0.08),
                               (210.0, 1.00, 0.85, 0.20, 0.30),
                               (277.0, 1.00, 1.00, 0.90, 0.90)]),
    "dist": ("Dist", [(0.0, 1.00, 1.00, 0.20, 0.60),
                      (8.0, 0.20, 0.90, 0.30, 0.10),
                      (14.0, 0.10, 0.30, 0.90, 0.02),
                      (17.4, 0.50, 0.00, 0.60, 0.00)]),
}
UNIT_DISTANCE = 2.0

# Image comparison: vtkImageDifference, as vtk.test.Testing uses it (with
# its 2-pixel shift and averaging search), but with a per-pixel tolerance
# (SetThreshold) of 16 instead of its lenient default of 105, under which a
# whole new colour map still passed. The test threshold applies to
# GetThresholdedError(). Measured: cell projection vs Bunyk ray cast
# 0.03-0.13, 2 ranks vs 1 rank 0.0, a colour-map change ~3800.
PIXEL_TOLERANCE = 16
DEFAULT_THRESHOLD = 2.0


def parse_args():
    parser = argparse.ArgumentParser()
    parser.add_argument("--plugin", default=None)
    parser.add_argument("--baselines", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD)
    args, _ = parser.parse_known_args(sys.argv[1:])
    return args


def rank():
    return servermanager.vtkProcessModule.GetProcessModule().GetPartitionId()


def num_ranks():
    return servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()


def load_plugin(path, ns):
    LoadPlugin(path, remote=False, ns=ns)


SCENE_BOUNDS = (-10.0, 10.0, -10.0, 10.0, -10.0, 10.0)


def make_scene():
    """Tetrahedralized Wavelet (RTData) plus a second point array, Dist;
    bounds SCENE_BOUNDS."""
    wavelet = Wavelet()
    calc = Calculator(Input=wavelet)
    calc.ResultArrayName = "Dist"
    calc.Function = "mag(coords)"
    return Tetrahedralize(Input=calc)


def make_view():
    view = CreateRenderView()
    view.ViewSize = SIZE
    view.OrientationAxesVisibility = 0
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [0.1, 0.1, 0.12]
    # Focal point off the grid so no pixel ray runs exactly along a cell edge.
    view.CameraPosition = [38.31, -52.17, 30.23]
    view.CameraFocalPoint = [0.31, -0.17, 0.23]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraViewAngle = 30.0
    view.CameraParallelProjection = 0
    return view


def show(source, view, rep_type):
    rep = Show(source, view)
    rep.Representation = rep_type
    return rep


def apply_state(rep, view, name):
    """Colour by the state's array with its own colour and opacity nodes."""
    array, nodes = STATES[name]
    ColorBy(rep, ("POINTS", array))
    lut = GetColorTransferFunction(array)
    lut.ColorSpace = "RGB"
    lut.Discretize = 0
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RGBPoints = [v for n in nodes for v in n[:4]]
    pwf = GetOpacityTransferFunction(array)
    pwf.Points = [v for n in nodes for v in (n[0], n[4], 0.5, 0.0)]
    rep.ScalarOpacityFunction = pwf
    rep.ScalarOpacityUnitDistance = UNIT_DISTANCE
    rep.SetScalarBarVisibility(view, False)


def show_resampled_volume(rep, view, blend_mode, state="rtdata"):
    """ParaView's own Volume representation of rep's field resampled to
    101^3 image data (its GPU ray caster), in place of rep, with the same
    colour map, opacity and unit distance; returns it."""
    source = rep.Input
    image = ResampleToImage(Input=source)
    image.SamplingDimensions = [101, 101, 101]
    Hide(source, view)
    volume = Show(image, view)
    volume.Representation = "Volume"
    apply_state(volume, view, state)
    volume.BlendMode = blend_mode
    return volume


def render_to(view, path):
    """Render and save a screenshot (written by rank 0)."""
    Render(view)
    SaveScreenshot(path, view, ImageResolution=SIZE, TransparentBackground=0)
    return path


def cell_projection_object(rep):
    """The local vtkCellProjectionVolumeRepresentation behind rep (the active
    representation of its vtkPVCompositeRepresentation)."""
    obj = rep.GetClientSideObject().GetActiveRepresentation()
    if obj is None or not obj.IsA("vtkCellProjectionVolumeRepresentation"):
        raise AssertionError("active representation is %s"
                             % (obj.GetClassName() if obj else None))
    return obj


def mapper_settings(rep):
    """Backend, Integration, NumberOfSamples, NumberOfThreads,
    NumberOfHashBlocks, MemoryBudget (MiB), ProgressiveRendering as the mapper
    reports them (information-only properties, via ClientServer)."""
    proxy = rep.SMProxy
    proxy.UpdatePropertyInformation()
    return [proxy.GetProperty(name).GetElement(0) for name in
            ("BackendInfo", "IntegrationInfo", "NumberOfSamplesInfo",
             "NumberOfThreadsInfo", "NumberOfHashBlocksInfo", "MemoryBudgetInfo",
             "ProgressiveRenderingInfo")]


def image_error(test_png, baseline_png):
    """vtkImageDifference thresholded error at PIXEL_TOLERANCE."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.vtkImagingCore import vtkImageDifference
    readers = []
    for path in (test_png, baseline_png):
        reader = vtkPNGReader()
        reader.SetFileName(path)
        reader.Update()
        readers.append(reader)
    diff = vtkImageDifference()
    diff.SetThreshold(PIXEL_TOLERANCE)
    diff.SetInputConnection(readers[0].GetOutputPort())
    diff.SetImageConnection(readers[1].GetOutputPort())
    diff.Update()
    return diff.GetThresholdedError(), diff


def save_diff(diff, path):
    from vtkmodules.vtkIOImage import vtkPNGWriter
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(diff.GetOutputPort())
    writer.Write()


def compare(test_png, baseline_png, threshold, failures):
    """Appends a message to failures when the images differ too much."""
    if not os.path.isfile(baseline_png):
        failures.append("missing baseline %s (run make_baselines.py)" % baseline_png)
        return None
    err, diff = image_error(test_png, baseline_png)
    status = "ok" if err <= threshold else "FAILED"
    print("image %s vs %s: error %.4f (threshold %.4f) %s"
          % (os.path.basename(test_png), os.path.basename(baseline_png),
             err, threshold, status))
    if err > threshold:
        save_diff(diff, os.path.splitext(test_png)[0] + ".diff.png")
        failures.append("%s differs from %s: %.4f > %.4f"
                        % (test_png, baseline_png, err, threshold))
    return err


def finish(failures, checks):
    """Prints a closing line and exits non-zero on failure."""
    for failure in failures:
        print("FAIL:", failure)
    passed = checks - len(failures)
    print("%d passed, %d failed" % (passed, len(failures)))
    sys.stdout.flush()
    sys.stderr.flush()
    if failures:
        # sys.exit() here crashes pvbatch's teardown (SIGSEGV); leave at once.
        os._exit(1)


def start(namespace, representation=REP_TYPE):
    """The tests' common start: arguments, the plugin (its proxies into
    namespace), a view, and the scene shown (by default with the Cell
    Projection Volume)."""
    args = parse_args()
    load_plugin(args.plugin, namespace)
    view = make_view()
    rep = show(make_scene(), view, representation)
    return args, view, rep
