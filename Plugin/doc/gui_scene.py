# SPDX-License-Identifier: BSD-3-Clause
# Scene for Plugin/doc/gui.png: run inside the ParaView GUI with
#   paraview --script=Plugin/doc/gui_scene.py   (plugin loaded via PV_PLUGIN_PATH)
from paraview.simple import *

wavelet = Wavelet(registrationName="Wavelet")
tets = Tetrahedralize(registrationName="Tetrahedralize", Input=wavelet)
view = GetActiveViewOrCreate("RenderView")
rep = Show(tets, view)
rep.Representation = "Cell Projection Volume"
ColorBy(rep, ("POINTS", "RTData"))
lut = GetColorTransferFunction("RTData")
lut.ApplyPreset("Cool to Warm", True)
pwf = GetOpacityTransferFunction("RTData")
pwf.Points = [37.0, 0.0, 0.5, 0.0, 150.0, 0.15, 0.5, 0.0, 277.0, 1.0, 0.5, 0.0]
rep.SetScalarBarVisibility(view, True)
view.OrientationAxesVisibility = 1
view.CameraPosition = [38.0, -52.0, 30.0]
view.CameraFocalPoint = [0.0, 0.0, 0.0]
view.CameraViewUp = [0.0, 0.0, 1.0]
SetActiveSource(tets)
Render(view)
