// SPDX-License-Identifier: BSD-3-Clause
// The volume property's shading and the renderer's lights as the engine's
// shading options, in eye coordinates.
#ifndef vtkCellProjectionShading_h
#define vtkCellProjectionShading_h

#include "cellproj/Types.h"

#include <string>

class vtkObject;
class vtkRenderer;
class vtkVolumeProperty;

namespace vtkCellProjection
{

// Fills options.shading: on where the property's ShadeOn is set (component
// 0), with its ambient, diffuse, specular and specular power, the
// renderer's two-sided lighting and its lights that are switched on (the
// headlight, scene and camera lights, a vtkLightKit's), the first
// MaxLights of them. A warning when more are on, or when shading is on with
// no light, once for each change (`warned`: what was said last).
void SetShadingOptions(vtkObject* self, vtkRenderer* ren, vtkVolumeProperty* property,
  cellproj::RenderOptions& options, std::string& warned);

}

#endif
