// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionBlend.h"

#include "vtkContourValues.h"
#include "vtkObject.h"
#include "vtkVolumeMapper.h"
#include "vtkVolumeProperty.h"

#include <cmath>
#include <sstream>

namespace vtkCellProjection
{

void SetBlendOptions(vtkObject* self, int blendMode, const double averageRange[2],
  vtkVolumeProperty* property, const double scalarRange[2], cellproj::RenderOptions& options,
  std::string& warned)
{
  std::ostringstream why;
  if (blendMode < vtkVolumeMapper::COMPOSITE_BLEND || blendMode > vtkVolumeMapper::ISOSURFACE_BLEND)
  {
    why << "Blend mode " << blendMode << " is not supported; rendering with composite blending.";
    blendMode = vtkVolumeMapper::COMPOSITE_BLEND;
  }
  options.blend = static_cast<cellproj::BlendMode>(blendMode);
  options.scalarRange[0] = scalarRange[0];
  options.scalarRange[1] = scalarRange[1];
  options.averageRange[0] = averageRange[0];
  options.averageRange[1] = averageRange[1];
  if (blendMode == vtkVolumeMapper::AVERAGE_INTENSITY_BLEND &&
    !(averageRange[0] <= averageRange[1]))
  {
    why << "AverageIPScalarRange (" << averageRange[0] << ", " << averageRange[1]
        << ") is empty; averaging over every scalar.";
    options.averageRange[0] = -1e300;
    options.averageRange[1] = 1e300;
  }
  options.isoValues.clear();
  if (blendMode == vtkVolumeMapper::ISOSURFACE_BLEND)
  {
    vtkContourValues* values = property ? property->GetIsoSurfaceValues() : nullptr;
    const int n = values ? values->GetNumberOfContours() : 0;
    int dropped = 0;
    for (int i = 0; i < n; ++i)
    {
      const double v = values->GetValue(i);
      if (std::isfinite(v) && options.isoValues.size() < cellproj::MaxIsoValues)
        options.isoValues.push_back(v);
      else
        ++dropped;
    }
    if (n == 0)
      why << "Isosurface blending with no isovalues (vtkVolumeProperty::GetIsoSurfaceValues()): "
             "nothing is drawn.";
    if (dropped)
      why << dropped << " of " << n << " isovalues left out: non-finite, or past the first "
          << cellproj::MaxIsoValues << " finite ones.";
  }
  if (why.str() != warned && !why.str().empty())
  {
    vtkWarningWithObjectMacro(self, << why.str());
  }
  warned = why.str();
}

}
