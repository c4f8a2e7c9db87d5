// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionColorMap.h"

#include "vtkColorTransferFunction.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkSmartPointer.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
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

// A copy of f without its nodes that hold a NaN or infinite number (which
// would turn the whole function's values into NaN), or f itself when it
// has none; dropped counts them.
vtkSmartPointer<vtkPiecewiseFunction> FiniteNodes(vtkPiecewiseFunction* f, int& dropped)
{
  dropped = 0;
  auto clean = vtkSmartPointer<vtkPiecewiseFunction>::New();
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[4];
    f->GetNodeValue(i, n);
    if (std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]) && std::isfinite(n[3]))
      clean->AddPoint(n[0], n[1], n[2], n[3]);
    else
      ++dropped;
  }
  if (!dropped)
    return f;
  clean->SetClamping(f->GetClamping());
  return clean;
}

vtkSmartPointer<vtkColorTransferFunction> FiniteNodes(vtkColorTransferFunction* f, int& dropped)
{
  dropped = 0;
  auto clean = vtkSmartPointer<vtkColorTransferFunction>::New();
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[6];
    f->GetNodeValue(i, n);
    if (std::all_of(n, n + 6, [](double v) { return std::isfinite(v); }))
      clean->AddRGBPoint(n[0], n[1], n[2], n[3], n[4], n[5]);
    else
      ++dropped;
  }
  if (!dropped)
    return f;
  clean->SetColorSpace(f->GetColorSpace());
  clean->SetHSVWrap(f->GetHSVWrap());
  clean->SetClamping(f->GetClamping());
  return clean;
}

template <class F>
vtkSmartPointer<F> Finite(vtkObject* self, F* f, const char* what)
{
  int dropped = 0;
  vtkSmartPointer<F> clean = FiniteNodes(f, dropped);
  if (dropped)
  {
    vtkWarningWithObjectMacro(self,
      "The " << what << " has " << dropped
             << " node(s) with NaN or infinite values; they are "
                "ignored.");
  }
  return clean;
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
  vtkColorTransferFunction* userCtf = gray ? nullptr : property->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* userGtf = gray ? property->GetGrayTransferFunction(0) : nullptr;
  vtkPiecewiseFunction* userOtf = property->GetScalarOpacity(0);
  vtkMTimeType key = property->GetMTime();
  for (vtkObject* o : {static_cast<vtkObject*>(userCtf), static_cast<vtkObject*>(userGtf),
         static_cast<vtkObject*>(userOtf)})
    if (o)
      key = std::max(key, o->GetMTime());
  if (key == cache.key && cache.property == property)
    return !cache.map.nodes.empty();
  cache.key = key;
  cache.property = property;
  cache.map.nodes.clear();
  ++cache.map.version;

  const auto ctfHeld = userCtf ? Finite(self, userCtf, "colour transfer function") : nullptr;
  const auto gtfHeld = userGtf ? Finite(self, userGtf, "grey transfer function") : nullptr;
  const auto otfHeld = userOtf ? Finite(self, userOtf, "scalar opacity function") : nullptr;
  vtkColorTransferFunction* ctf = ctfHeld;
  vtkPiecewiseFunction* gtf = gtfHeld;
  vtkPiecewiseFunction* otf = otfHeld;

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
  if (!(unit > 0.0) || !std::isfinite(unit))
  {
    vtkWarningWithObjectMacro(
      self, "ScalarOpacityUnitDistance " << unit << " is not a positive number; using 1.");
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
  cache.map.unitDistance = unit;
  return true;
}

} // namespace vtkCellProjection
