// SPDX-License-Identifier: BSD-3-Clause
// The mapper's blend mode, average range and the volume property's
// isovalues as the engine's blend options.
#ifndef vtkCellProjectionBlend_h
#define vtkCellProjectionBlend_h

#include "cellproj/Types.h"

#include <string>

class vtkObject;
class vtkVolumeProperty;

namespace vtkCellProjection
{

// Fills options.blend, scalarRange, averageRange and isoValues. Settings
// the engine cannot take are replaced (a mode it lacks by composite, the
// non-finite isovalues and those past MaxIsoValues left out), with a
// warning when `warned` (what was said last) differs from it.
void SetBlendOptions(vtkObject* self, int blendMode, const double averageRange[2],
  vtkVolumeProperty* property, const double scalarRange[2], cellproj::RenderOptions& options,
  std::string& warned);

}

#endif
