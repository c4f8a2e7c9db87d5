// SPDX-License-Identifier: BSD-3-Clause
// Adapts a renderer's camera, the volume's matrix and the z-buffer to the
// engine's plain View.
#ifndef vtkCellProjectionView_h
#define vtkCellProjectionView_h

#include "cellproj/Types.h"

#include <vector>

class vtkPlaneCollection;
class vtkRenderer;
class vtkVolume;

namespace vtkCellProjection
{

// width x height: the image the engine renders, covering the whole viewport.
void MakeView(vtkRenderer* ren, vtkVolume* vol, int width, int height, cellproj::View& view);

// The mapper's clipping planes (world coordinates, the side the normal
// points to kept, as VTK's mappers keep it) in the view, in eye coordinates:
// the first MaxClipPlanes of them; planes with a zero or non-finite normal
// are left out. Returns how many planes were given.
int SetClippingPlanes(vtkRenderer* ren, vtkPlaneCollection* planes, cellproj::View& view);

// Converts window depths in [0, 1] (the viewport's z-buffer, zw x zh) into
// eye depths per image pixel; opaque geometry stops rays there.
void DepthFromZBuffer(
  const cellproj::View& view, const float* zbuffer, int zw, int zh, std::vector<float>& depth);

}

#endif
