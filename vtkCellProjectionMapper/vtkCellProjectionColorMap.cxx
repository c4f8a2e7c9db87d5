#include "vtkCellProjectionColorMap.h"

#include "vtkColorTransferFunction.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <vector>

namespace vtkCellProjection
{
namespace
{

bool LinearNodes(vtkPiecewiseFunction* f)
{
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[4];
    f->GetNodeValue(i, n);
    if (n[2] != 0.5 || n[3] != 0.0)
      return false;
  }
  return true;
}

bool LinearNodes(vtkColorTransferFunction* f)
{
  if (f->GetColorSpace() != VTK_CTF_RGB)
    return false;
  for (int i = 0; i < f->GetSize(); ++i)
  {
    double n[6];
    f->GetNodeValue(i, n);
    if (n[4] != 0.5 || n[5] != 0.0)
      return false;
  }
  return true;
}

} // namespace

bool UpdateColorMap(vtkObject* self, vtkVolumeProperty* property, ColorMapCache& cache)
{
  if (!property)
  {
    vtkErrorWithObjectMacro(self, "The volume has no vtkVolumeProperty.");
    return false;
  }
  const bool gray = property->GetColorChannels(0) == 1;
  vtkColorTransferFunction* ctf = gray ? nullptr : property->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* gtf = gray ? property->GetGrayTransferFunction(0) : nullptr;
  vtkPiecewiseFunction* otf = property->GetScalarOpacity(0);
  vtkMTimeType key = property->GetMTime();
  for (vtkObject* o : {static_cast<vtkObject*>(ctf), static_cast<vtkObject*>(gtf),
         static_cast<vtkObject*>(otf)})
    if (o)
      key = std::max(key, o->GetMTime());
  if (key == cache.key && cache.property == property)
    return !cache.map.nodes.empty();
  cache.key = key;
  cache.property = property;
  cache.map.nodes.clear();
  ++cache.map.version;

  if ((!ctf || ctf->GetSize() == 0) && (!gtf || gtf->GetSize() == 0))
  {
    vtkErrorWithObjectMacro(self, "The volume property's colour transfer function has no nodes.");
    return false;
  }
  if (!otf || otf->GetSize() == 0)
  {
    vtkErrorWithObjectMacro(self, "The volume property's scalar opacity function has no nodes.");
    return false;
  }
  double unit = property->GetScalarOpacityUnitDistance(0);
  if (!(unit > 0.0))
  {
    vtkWarningWithObjectMacro(self, "ScalarOpacityUnitDistance " << unit << " is not positive; using 1.");
    unit = 1.0;
  }

  // The colour map's control points: every node of either function, plus
  // subdivisions where a function is not linear between its nodes.
  std::vector<double> xs;
  double n[6];
  for (int i = 0; ctf && i < ctf->GetSize(); ++i)
    ctf->GetNodeValue(i, n), xs.push_back(n[0]);
  for (int i = 0; gtf && i < gtf->GetSize(); ++i)
    gtf->GetNodeValue(i, n), xs.push_back(n[0]);
  for (int i = 0; i < otf->GetSize(); ++i)
    otf->GetNodeValue(i, n), xs.push_back(n[0]);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  const bool linear = (ctf ? LinearNodes(ctf) : LinearNodes(gtf)) && LinearNodes(otf);
  if (!linear && xs.size() > 1)
  {
    std::vector<double> fine;
    for (size_t i = 0; i + 1 < xs.size(); ++i)
      for (int k = 0; k < NonLinearSubdivisions; ++k)
        fine.push_back(xs[i] + (xs[i + 1] - xs[i]) * k / NonLinearSubdivisions);
    fine.push_back(xs.back());
    xs.swap(fine);
  }
  for (double x : xs)
  {
    double rgb[3];
    if (ctf)
      ctf->GetColor(x, rgb);
    else
      rgb[0] = rgb[1] = rgb[2] = gtf->GetValue(x);
    const double opacity = std::min(1.0, std::max(0.0, otf->GetValue(x)));
    cache.map.nodes.push_back({x, static_cast<float>(rgb[0]), static_cast<float>(rgb[1]),
      static_cast<float>(rgb[2]), static_cast<float>(opacity / unit)});
  }
  cache.map.clampBelow = cache.map.clampAbove = otf->GetClamping() != 0;
  return true;
}

} // namespace vtkCellProjection
