// SPDX-License-Identifier: BSD-3-Clause
// Reads a vtkVolumeProperty's transfer functions into the engine's colour
// map (paper section 3.1), re-reading them only when they change.
#ifndef vtkCellProjectionColorMap_h
#define vtkCellProjectionColorMap_h

#include "cellproj/Types.h"

#include "vtkType.h"

class vtkObject;
class vtkVolumeProperty;

namespace vtkCellProjection
{

struct ColorMapCache
{
  cellproj::ColorMap map;
  vtkMTimeType key = 0;
  const void* property = nullptr;
};

// Returns false (after an error message) when the property cannot be used.
bool UpdateColorMap(vtkObject* self, vtkVolumeProperty* property, ColorMapCache& cache);

// Control points per transfer-function interval added when the functions
// are not piecewise linear (HSV/Lab interpolation, midpoint, sharpness).
constexpr int NonLinearSubdivisions = 32;

}

#endif
