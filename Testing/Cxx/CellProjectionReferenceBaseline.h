// SPDX-License-Identifier: BSD-3-Clause
// Renders a scene's volume with the independent long-double reference
// renderer (engine/testing/Reference.h) over the renderer's background: the
// baseline for scenes no VTK mapper renders correctly.
#ifndef CellProjectionReferenceBaseline_h
#define CellProjectionReferenceBaseline_h

#include "vtkSmartPointer.h"

class vtkImageData;
class vtkRenderer;
class vtkVolume;

namespace CellProjectionScenes
{
vtkSmartPointer<vtkImageData> RenderReference(
  vtkRenderer* ren, vtkVolume* volume, int width, int height);
}

#endif
